// Runs the real `budvln` binary and checks what a user sees.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "testing.h"

namespace {

using budvln::testing::CountLines;
using budvln::testing::RunBudvln;
using budvln::testing::SourceDir;

TEST(CliTest, HelpListsSubcommands) {
  const auto r = RunBudvln("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("version"), std::string::npos);
  EXPECT_NE(r.out.find("config"), std::string::npos);
}

TEST(CliTest, VersionNamesDependencies) {
  const auto r = RunBudvln("version");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("budvln 0.", 0), 0u) << r.out;
  for (const char* dep : {"Eigen3", "fastrtps", "embree", "yaml-cpp", "spdlog", "opencv", "TBB"}) {
    EXPECT_NE(r.out.find(dep), std::string::npos) << dep;
  }
}

TEST(CliTest, ConfigShowMergesFileAndOverrides) {
  const auto r = RunBudvln("config show --config " + SourceDir().string() +
                           "/configs/quickstart.yaml --set run.seed=77");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("seed: 77"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("name: quickstart"), std::string::npos) << r.out;
}

TEST(CliTest, ConfigDefaultsMatchesTheCheckedInFile) {
  const auto r = RunBudvln("config defaults");
  EXPECT_EQ(r.code, 0) << r.err;
  std::ifstream in(SourceDir() / "configs/defaults.yaml");
  const std::string file((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(r.out, file) << "configs/defaults.yaml is stale: regenerate it with "
                            "'budvln config defaults > configs/defaults.yaml'";
}

TEST(CliTest, BadFlagIsOneLineAndExitCodeTwo) {
  const auto r = RunBudvln("config show --no-such-flag");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("budvln: error: ", 0), 0u) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(CliTest, UnknownSubcommandIsExitCodeTwo) {
  const auto r = RunBudvln("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
}

TEST(CliTest, BadConfigValueIsOneLineAndExitCodeOne) {
  const auto r = RunBudvln("config show --set run.threads=zero");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err,
            "budvln: error: --set run.threads=zero: key 'run.threads': expected an integer, got "
            "'zero'\n");
}

TEST(CliTest, MisspeltKeyGetsASuggestion) {
  const auto r = RunBudvln("config show --set run.sede=3");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("did you mean 'run.seed'?"), std::string::npos) << r.err;
}

}  // namespace
