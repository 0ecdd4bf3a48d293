// VLN-CE's own R2R-CE val_seen split (BUDVLN_REAL_DATA/r2r-ce), read as
// budvln reads any dataset: every field validated, its own vocabulary, the
// ground truth joined by episode id; and a predictions file for it written
// and read back in the leaderboard's schema.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "env/dataset.h"
#include "testing.h"

namespace budvln::env {
namespace {

namespace fs = std::filesystem;

TEST(RealData, R2rCeValSeenReadsWithItsOwnVocabularyAndGroundTruth) {
  const char* real = std::getenv("BUDVLN_REAL_DATA");
  if (real == nullptr) GTEST_SKIP() << "BUDVLN_REAL_DATA is not set: R2R-CE val_seen not read";
  const fs::path root = fs::path(real) / "r2r-ce" / "R2R_VLNCE_v1-3_preprocessed";
  const Dataset d = ReadDataset(root.string(), "val_seen");
  // The counts the data's README states.
  EXPECT_EQ(d.episodes.size(), 778u);
  EXPECT_EQ(d.vocab.size(), 2504u);
  EXPECT_TRUE(d.has_gt);
  std::set<int64_t> paths;
  std::set<std::string> scenes;
  for (const Episode& e : d.episodes) {
    paths.insert(e.trajectory_id);
    scenes.insert(e.scene_id);
    ASSERT_EQ(e.scene_id.rfind("mp3d/", 0), 0u) << e.scene_id;
    ASSERT_GE(e.reference_path.size(), 2u) << e.episode_id;
    ASSERT_FALSE(e.instruction_tokens.empty()) << e.episode_id;
    for (int32_t t : e.instruction_tokens) {
      ASSERT_GE(t, 0);
      ASSERT_LT(static_cast<size_t>(t), d.vocab.size()) << e.episode_id;
    }
    // The ground truth's actions end in STOP and its locations are one per
    // forward step plus the start.
    ASSERT_FALSE(e.gt_actions.empty()) << e.episode_id;
    EXPECT_EQ(e.gt_actions.back(), 0) << e.episode_id;
    EXPECT_EQ(e.gt_locations.size(), static_cast<size_t>(e.gt_forward_steps) + 1) << e.episode_id;
  }
  EXPECT_EQ(paths.size(), 259u);
  EXPECT_EQ(scenes.size(), 53u);

  // Predictions for the first episodes: the leaderboard's schema, keyed by
  // the episode id as a string, each step {position, heading, stop}, the
  // first the start, the last the STOP.
  testing::TempDir dir;
  Predictions p;
  for (size_t i = 0; i < 3; ++i) {
    const Episode& e = d.episodes[i];
    p[e.episode_id] = {{e.start_position, 0.0, false}, {e.goal_position, 1.5, true}};
  }
  const std::string path = (dir / "predictions.json").string();
  WritePredictions(p, path);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str());
  ASSERT_TRUE(j.is_object());
  ASSERT_EQ(j.size(), 3u);
  for (const auto& [key, steps] : j.items()) {
    EXPECT_NE(d.Find(std::stoll(key)), nullptr) << key;
    ASSERT_TRUE(steps.is_array());
    ASSERT_EQ(steps.size(), 2u);
    for (const auto& s : steps) {
      EXPECT_EQ(s.size(), 3u) << s.dump();
      EXPECT_TRUE(s["position"].is_array() && s["position"].size() == 3) << s.dump();
      EXPECT_TRUE(s["heading"].is_number()) << s.dump();
      EXPECT_TRUE(s["stop"].is_boolean()) << s.dump();
    }
    EXPECT_FALSE(steps.front()["stop"].get<bool>());
    EXPECT_TRUE(steps.back()["stop"].get<bool>());
  }
  const Predictions back = ReadPredictions(path);
  ASSERT_EQ(back.size(), p.size());
  for (const auto& [id, steps] : p) {
    ASSERT_EQ(back.at(id).size(), steps.size()) << id;
    for (size_t i = 0; i < steps.size(); ++i) {
      EXPECT_EQ(back.at(id)[i].position, steps[i].position) << id;
      EXPECT_EQ(back.at(id)[i].heading, steps[i].heading) << id;
      EXPECT_EQ(back.at(id)[i].stop, steps[i].stop) << id;
    }
  }
}

}  // namespace
}  // namespace budvln::env
