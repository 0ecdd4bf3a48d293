// `budvln dataset check` and `budvln dataset map` end to end (a separate
// binary that depends on the budvln target).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "env/dataset.h"
#include "env/dataset_check.h"
#include "env/gzip.h"
#include "env/scene_io.h"
#include "sample_dataset.h"
#include "testing.h"

namespace budvln::env {
namespace {

using testing_data::MakeSampleDataset;
using testing_data::WriteSampleRoot;

TEST(DatasetCheck, AcceptsAGoodDatasetAndReportsStatistics) {
  testing::TempDir dir;
  WriteSampleRoot(dir.path(), MakeSampleDataset());
  const auto r = testing::RunBudvln("dataset check " + dir.path().string());
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("val_seen: 6 episodes, 3 trajectories, 1 scenes"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("ok: 6 of 6 episodes ok"), std::string::npos) << r.out;
}

TEST(DatasetCheck, ReportsEpisodesOffTheNavmeshAndBadGroundTruth) {
  testing::TempDir dir;
  Dataset d = MakeSampleDataset();
  d.episodes[1].goal_position = {100, 0, 100};  // off the navmesh
  d.episodes[2].gt_locations[1][0] += 0.5;      // gt does not replay
  WriteSampleRoot(dir.path(), d);
  const auto r = testing::RunBudvln("dataset check " + dir.path().string());
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("episode 101: episode 101: goals[0].position"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("episode 102: ground truth"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("2 of 6 episodes failed"), std::string::npos) << r.err;
  // The same through the library.
  SceneCache cache((dir / "scenes").string(), NavMeshConfig{});
  const DatasetCheckReport rep = CheckDataset(d, &cache, EnvConfig{}, kDefaultReplayTolerance);
  EXPECT_EQ(rep.failed, 2);
  EXPECT_EQ(rep.problems.size(), 2u);
}

TEST(DatasetCheck, MalformedFileIsOneErrorLine) {
  testing::TempDir dir;
  WriteSampleRoot(dir.path(), MakeSampleDataset(2));
  WriteGzipFile(EpisodesPath(dir.path().string(), "val_seen"), "{\"episodes\": 3}");
  const auto r = testing::RunBudvln("dataset check " + dir.path().string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("instruction_vocab"), std::string::npos) << r.err;
}

TEST(DatasetMap, DrawsAPngOfAnEpisode) {
  testing::TempDir dir;
  WriteSampleRoot(dir.path(), MakeSampleDataset(2));
  const std::string png = (dir / "map.png").string();
  const auto r = testing::RunBudvln("dataset map --dataset " + dir.path().string() +
                                    " --split val_seen --episode 100 -o " + png);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::ifstream in(png, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  // "<png>: <w>x<h> map of <scene>", the size read back from the PNG's header.
  char header[16] = {};
  in.read(header, 16);  // IHDR: length, type, then width and height (big-endian)
  auto be32 = [](const char* p) {
    return (uint32_t(uint8_t(p[0])) << 24) | (uint32_t(uint8_t(p[1])) << 16) |
           (uint32_t(uint8_t(p[2])) << 8) | uint32_t(uint8_t(p[3]));
  };
  const std::string size =
      std::to_string(be32(header + 8)) + "x" + std::to_string(be32(header + 12));
  EXPECT_NE(r.out.find(png + ": " + size + " map of "), std::string::npos) << r.out;
  const auto bad = testing::RunBudvln("dataset map --dataset " + dir.path().string() +
                                      " --split val_seen --episode 999 -o " + png);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("no episode 999"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace budvln::env
