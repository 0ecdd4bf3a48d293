// One thread and two threads generate byte-identical datasets: every house
// draws from its own seeded streams and files are assembled in house order.
#include <gtest/gtest.h>

#include "gen_testing.h"
#include "testing.h"

namespace budvln::env::gen {
namespace {

TEST(GenerateConcurrent, OneAndTwoThreadsGiveIdenticalFiles) {
  constexpr uint64_t kSeed = 21;
  budvln::testing::TempDir one, two;
  GenerateDataset(testing::TinyOptions(one.path(), kSeed, 1));
  GenerateDataset(testing::TinyOptions(two.path(), kSeed, 2));
  const auto a = testing::ReadTree(one.path());
  const auto b = testing::ReadTree(two.path());
  ASSERT_GT(a.size(), 10u);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs between 1 and 2 threads";
  }
}

}  // namespace
}  // namespace budvln::env::gen
