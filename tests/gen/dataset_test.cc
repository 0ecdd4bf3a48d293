// A generated dataset as files: it reads back with env's dataset reader,
// every episode passes the dataset checks (start and goal on one island,
// ground truth replays to success), splits share no houses, and the same
// seed gives byte-identical files.
#include "env/dataset.h"

#include <gtest/gtest.h>

#include <set>

#include "env/dataset_check.h"
#include "env/env.h"
#include "env/scene_cache.h"
#include "gen_testing.h"
#include "testing.h"

namespace budvln::env::gen {
namespace {

constexpr uint64_t kSeed = 5;

class GeneratedDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new budvln::testing::TempDir;
    summary_ = GenerateDataset(testing::TinyOptions(dir_->path(), kSeed, 2));
  }
  static void TearDownTestSuite() { delete dir_; }
  static budvln::testing::TempDir* dir_;
  static DatasetSummary summary_;
};
budvln::testing::TempDir* GeneratedDataset::dir_ = nullptr;
DatasetSummary GeneratedDataset::summary_;

std::set<std::string> Scenes(const Dataset& d) {
  std::set<std::string> s;
  for (const Episode& e : d.episodes) s.insert(e.scene_id);
  return s;
}

TEST_F(GeneratedDataset, SplitsHaveTheirSizesAndShareNoHeldOutHouses) {
  const std::string root = dir_->path().string();
  EXPECT_EQ(ListSplits(root),
            (std::vector<std::string>{"test", "train", "val_seen", "val_unseen"}));
  const Dataset train = ReadDataset(root, "train");
  const Dataset seen = ReadDataset(root, "val_seen");
  const Dataset unseen = ReadDataset(root, "val_unseen");
  const Dataset test = ReadDataset(root, "test");
  EXPECT_EQ(static_cast<int>(train.episodes.size()), kTinySizes.train_episodes);
  EXPECT_EQ(static_cast<int>(seen.episodes.size()), kTinySizes.val_seen_episodes);
  EXPECT_EQ(static_cast<int>(unseen.episodes.size()), kTinySizes.val_unseen_episodes);
  EXPECT_EQ(static_cast<int>(test.episodes.size()), kTinySizes.test_episodes);
  const auto tr = Scenes(train), vs = Scenes(seen), vu = Scenes(unseen), te = Scenes(test);
  EXPECT_EQ(static_cast<int>(tr.size()), kTinySizes.train_houses);
  EXPECT_EQ(static_cast<int>(vu.size()), kTinySizes.val_unseen_houses);
  EXPECT_EQ(static_cast<int>(te.size()), kTinySizes.test_houses);
  for (const std::string& s : vu) {
    EXPECT_EQ(tr.count(s), 0u) << s;
    EXPECT_EQ(te.count(s), 0u) << s;
  }
  for (const std::string& s : te) EXPECT_EQ(tr.count(s), 0u) << s;
  for (const std::string& s : vs) EXPECT_EQ(tr.count(s), 1u) << "val_seen uses train houses";
  // val_seen paths are new paths, not train paths again.
  std::set<std::vector<double>> train_starts;
  for (const Episode& e : train.episodes) {
    train_starts.insert({e.start_position[0], e.start_position[1], e.start_position[2]});
  }
  for (const Episode& e : seen.episodes) {
    EXPECT_EQ(train_starts.count({e.start_position[0], e.start_position[1], e.start_position[2]}),
              0u);
  }
  // Episode ids are unique over the dataset; a path has
  // gen.instructions_per_path episodes (3), fewer only where a split's
  // episode count is not a multiple of it.
  std::set<int64_t> ids;
  std::map<int64_t, int> per_path;
  for (const Dataset* d : {&train, &seen, &unseen, &test}) {
    for (const Episode& e : d->episodes) {
      EXPECT_TRUE(ids.insert(e.episode_id).second) << e.episode_id;
      ++per_path[e.trajectory_id];
    }
  }
  const int ipp = GenConfig{}.instructions_per_path;
  size_t full = 0;
  for (const auto& [path, n] : per_path) {
    EXPECT_GE(n, 1);
    EXPECT_LE(n, ipp);
    full += n == ipp ? 1 : 0;
  }
  EXPECT_GE(full, per_path.size() * 9 / 10) << "most paths carry " << ipp << " instructions";
}

TEST_F(GeneratedDataset, EveryEpisodePassesTheDatasetChecks) {
  const std::string root = dir_->path().string();
  SceneCache cache((dir_->path() / "scenes").string(), NavMeshConfig{});
  const EnvConfig config;
  for (const std::string& split : ListSplits(root)) {
    const Dataset d = ReadDataset(root, split);
    ASSERT_TRUE(d.has_gt) << split;
    EXPECT_GT(d.vocab.size(), 50u);
    for (const Episode& e : d.episodes) {
      SCOPED_TRACE(split + " episode " + std::to_string(e.episode_id));
      const auto scene = cache.Get(e.scene_id);
      ASSERT_FALSE(scene->scene.objects.empty());
      EXPECT_EQ(e.instruction_tokens.size(), static_cast<size_t>(config.max_instruction_tokens));
      EXPECT_NE(e.instruction_tokens[0], kPadIndex);
      for (int32_t t : e.instruction_tokens) EXPECT_NE(t, kUnkIndex);
      Env env(scene->navmesh, config);
      env.Reset(e);  // throws when start or goal is off the navmesh or unreachable
      EXPECT_NEAR(env.l_star(), e.geodesic_distance, 1e-3);
      for (uint8_t a : e.gt_actions) {
        ASSERT_FALSE(env.done());
        env.Step(static_cast<Action>(a));
      }
      EXPECT_TRUE(env.done());
      EXPECT_EQ(env.Metrics().success, 1.0);
      EXPECT_LT(env.distance_to_goal(), e.goal_radius);
      EXPECT_EQ(env.positions().size(), e.gt_locations.size());
    }
    // And env's own dataset checker (what `budvln dataset check` runs).
    constexpr double kToleranceM = 0.01;
    const DatasetCheckReport report = CheckDataset(d, &cache, config, kToleranceM);
    EXPECT_EQ(report.failed, 0) << split << ": "
                                << (report.problems.empty() ? "" : report.problems[0]);
    EXPECT_EQ(report.episodes, static_cast<int64_t>(d.episodes.size()));
  }
}

TEST_F(GeneratedDataset, SameSeedGivesByteIdenticalFiles) {
  budvln::testing::TempDir again;
  GenerateDataset(testing::TinyOptions(again.path(), kSeed, 2));
  const auto a = testing::ReadTree(dir_->path());
  const auto b = testing::ReadTree(again.path());
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs";
  }
  budvln::testing::TempDir other;
  GenerateDataset(testing::TinyOptions(other.path(), kSeed + 1, 2));
  EXPECT_NE(testing::ReadTree(other.path()).at("train/train.json.gz"), a.at("train/train.json.gz"));
}

}  // namespace
}  // namespace budvln::env::gen
