// `budvln generate`, `budvln dataset check`, `dataset stats` and `dataset
// baselines` end to end on the tiny preset (a binary that depends on the
// budvln target).
#include <gtest/gtest.h>

#include <filesystem>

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

}  // namespace
}  // namespace budvln::env::gen
