// `budvln generate`, `budvln dataset check`, `dataset stats`, `dataset
// baselines` and `dataset export-habitat` end to end on the tiny preset (a
// binary that depends on the budvln target).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "testing.h"

namespace budvln::env::gen {
namespace {

TEST(GenerateCli, GeneratesACheckedDatasetWithStatsAndBaselines) {
  budvln::testing::TempDir dir;
  const std::string out = (dir.path() / "tiny").string();
  const auto gen =
      budvln::testing::RunBudvln("generate --preset tiny --seed 3 --quiet --out " + out);
  ASSERT_EQ(gen.code, 0) << gen.out << gen.err;
  EXPECT_NE(gen.out.find("train          30 episodes in 3 houses"), std::string::npos) << gen.out;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "tiny/scenes/gen/house_000/house_000.glb"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "tiny/val_unseen/val_unseen_gt.json.gz"));

  const auto check = budvln::testing::RunBudvln("dataset check " + out);
  EXPECT_EQ(check.code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("ok: 30 of 30 episodes ok"), std::string::npos) << check.out;

  const auto stats = budvln::testing::RunBudvln("dataset stats " + out);
  EXPECT_EQ(stats.code, 0) << stats.out << stats.err;
  EXPECT_NE(stats.out.find("R2R-CE train"), std::string::npos) << stats.out;
  EXPECT_GT(std::filesystem::file_size(dir.path() / "tiny/stats.png"), 1000u);

  const auto base = budvln::testing::RunBudvln("dataset baselines " + out);
  EXPECT_EQ(base.code, 0) << base.out << base.err;
  EXPECT_NE(base.out.find("oracle     1.000"), std::string::npos) << base.out;

  const auto bad = budvln::testing::RunBudvln("generate --preset huge --out " + out);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("unknown preset 'huge'"), std::string::npos) << bad.err;
}

// The export, then `dataset check` on it as a user would run it (habitat's
// layout, scene ids under scene_datasets/), and a second export refused.
TEST(GenerateCli, ExportsForHabitatAndTheExportPassesTheCheck) {
  budvln::testing::TempDir dir;
  const std::string in = (dir.path() / "tiny").string();
  const std::string out = (dir.path() / "habitat").string();
  ASSERT_EQ(budvln::testing::RunBudvln("generate --preset tiny --seed 3 --quiet --out " + in).code,
            0);
  const std::string args = "dataset export-habitat " + in + " " + out +
                           " --name tiny --split val_unseen --texels-per-m 16 --threads 2";
  const auto ex = budvln::testing::RunBudvln(args);
  ASSERT_EQ(ex.code, 0) << ex.out << ex.err;
  EXPECT_NE(
      ex.out.find(out + ": exported 12 episodes in 2 scenes (splits: val_unseen) for habitat-sim"),
      std::string::npos)
      << ex.out;
  const auto check = budvln::testing::RunBudvln(
      "dataset check " + out + "/datasets/tiny --scenes " + out + "/scene_datasets");
  EXPECT_EQ(check.code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("ok: 12 of 12 episodes ok"), std::string::npos) << check.out;
  const auto again = budvln::testing::RunBudvln(args);
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("exists; export-habitat never overwrites (pass --overwrite)"),
            std::string::npos)
      << again.err;
  EXPECT_EQ(budvln::testing::CountLines(again.err), 1) << again.err;
  EXPECT_EQ(budvln::testing::RunBudvln(args + " --overwrite").code, 0);
}

// Without --quiet a bar on stderr: one update per finished house, in order,
// each redrawn over the last (\r), the last one full and ended by a newline;
// stdout holds only the summary.
TEST(GenerateCli, ProgressBarCountsEveryHouseOnceAndEndsFull) {
  budvln::testing::TempDir dir;
  const std::string out = (dir.path() / "tiny").string();
  const auto gen =
      budvln::testing::RunBudvln("generate --preset tiny --seed 3 --threads 2 --out " + out);
  ASSERT_EQ(gen.code, 0) << gen.out << gen.err;
  EXPECT_EQ(gen.out.find("generating ["), std::string::npos) << gen.out;
  ASSERT_FALSE(gen.err.empty());
  EXPECT_EQ(gen.err.back(), '\n') << gen.err;
  std::vector<std::string> parts;
  std::stringstream in(gen.err.substr(gen.err.find('\r')));
  for (std::string part; std::getline(in, part, '\r');) {
    if (!part.empty()) parts.push_back(part);
  }
  ASSERT_FALSE(parts.empty()) << gen.err;
  // "generating [###       ] 3/8 houses  0.4 s" (std::regex is avoided: GCC 12
  // warns inside it under the sanitizer build).
  const std::string head = "generating [";
  int total = -1;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    ASSERT_EQ(part.rfind(head, 0), 0u) << "'" << part << "'";
    const size_t close = part.find(']');
    ASSERT_EQ(close, head.size() + 30) << "'" << part << "'";
    const std::string bar = part.substr(head.size(), 30);
    const size_t filled = bar.find_first_not_of('#');
    const size_t hashes = filled == std::string::npos ? bar.size() : filled;
    EXPECT_EQ(bar.find_first_not_of(' ', hashes), std::string::npos) << "'" << part << "'";
    int done = -1;
    double seconds = -1;
    ASSERT_EQ(std::sscanf(part.c_str() + close + 1, " %d/%d houses %lf", &done, &total, &seconds),
              3)
        << "'" << part << "'";
    EXPECT_GE(seconds, 0.0);
    const std::string end = part.back() == '\n' ? " s\n" : " s";
    EXPECT_EQ(part.compare(part.size() - end.size(), end.size(), end), 0) << "'" << part << "'";
    EXPECT_EQ(done, static_cast<int>(i) + 1) << "updates arrive in order, once per house";
    EXPECT_EQ(hashes, static_cast<size_t>(done * 30 / total)) << part;
    EXPECT_EQ(part.back() == '\n', done == total) << part;
  }
  EXPECT_EQ(static_cast<int>(parts.size()), total);
  EXPECT_NE(gen.out.find(std::to_string(total) + " houses"), std::string::npos) << gen.out;
}

}  // namespace
}  // namespace budvln::env::gen
