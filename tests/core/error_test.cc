#include "core/error.h"

#include <gtest/gtest.h>

namespace budvln {
namespace {

TEST(ErrorTest, FailFormatsOneLine) {
  try {
    Fail("file '{}': field '{}' is {}", "a.json", "x", 3);
    FAIL() << "Fail returned";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "file 'a.json': field 'x' is 3");
  }
}

TEST(ErrorDeathTest, CheckAbortsWithFileAndLine) {
  const int two = 2;
  EXPECT_DEATH(BUDVLN_CHECK_EQ(two, 3) << "context", "error_test.cc:.*check failed.*two.*context");
  EXPECT_DEATH(BUDVLN_CHECK(two < 1), "check failed: two < 1");
}

TEST(ErrorTest, PassingCheckHasNoEffect) {
  int evaluated = 0;
  BUDVLN_CHECK(++evaluated == 1) << "never printed";
  EXPECT_EQ(evaluated, 1);
}

}  // namespace
}  // namespace budvln

namespace budvln {
namespace {

TEST(ErrorTest, MessagesStayOneLineWhateverTheInputEchoedInThem) {
  // A key read from a corrupt file, with a newline, a NUL and an escape.
  const std::string key = std::string("up\nkey") + '\0' + "x\x1b[2J";
  try {
    Fail("config.yaml:2: unknown key '{}'", key);
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "config.yaml:2: unknown key 'up\\nkey\\x00x\\x1b[2J'");
  }
  EXPECT_EQ(OneLine("plain text, 'quoted' & UTF-8: é"), "plain text, 'quoted' & UTF-8: é");
}

}  // namespace
}  // namespace budvln
