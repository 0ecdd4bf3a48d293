// A small split on the 10-room sample scene with oracle ground truth, shared
// by the dataset tests.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "env/dataset.h"
#include "env/ground_truth.h"
#include "env/sample_scenes.h"
#include "env/scene_io.h"

namespace budvln::env::testing_data {

inline constexpr const char* kSampleSceneId = "sample/grid/grid.glb";

inline Dataset MakeSampleDataset(int episodes = 6) {
  auto mesh = NavMesh::Build(RoomGrid(2, 5, 4), NavMeshConfig{});
  Env env(mesh, EnvConfig{});
  Rng rng(99);
  Dataset d;
  d.split = "val_seen";
  const std::vector<std::string> texts = {"Walk past the red table, then turn left.",
                                          "Go into the kitchen's door and stop?",
                                          "Exit the room and wait by the table"};
  d.vocab = Vocab::FromTexts(texts);
  const int32_t island = mesh->largest_island();
  for (int i = 0; i < episodes; ++i) {
    Episode e;
    e.episode_id = 100 + i;
    e.trajectory_id = 7 + i / 2;
    e.scene_id = kSampleSceneId;
    e.start_position = ToDouble(env.query()->RandomPoint(&rng, island).position);
    e.goal_position = ToDouble(env.query()->RandomPoint(&rng, island).position);
    e.start_rotation = QuaternionFromYaw(rng.Uniform(-kPi, kPi));
    std::vector<Vec3f> path;
    env.query()->Path(env.query()->Snap(ToFloat(e.start_position)),
                      env.query()->Snap(ToFloat(e.goal_position)), &path);
    for (const Vec3f& p : path) e.reference_path.push_back(ToDouble(p));
    e.geodesic_distance =
        env.query()->GeodesicDistance(ToFloat(e.start_position), ToFloat(e.goal_position));
    e.instruction_text = texts[i % texts.size()];
    e.instruction_tokens = d.vocab.Encode(e.instruction_text, 12);
    EXPECT_TRUE(RecordGroundTruth(&env, &e));
    d.episodes.push_back(e);
  }
  d.has_gt = true;
  return d;
}

// A dataset root with its scenes in <root>/scenes, as `budvln generate` writes.
inline void WriteSampleRoot(const std::filesystem::path& root, const Dataset& d) {
  const auto scene = root / "scenes" / kSampleSceneId;
  std::filesystem::create_directories(scene.parent_path());
  SaveScene(RoomGrid(2, 5, 4), scene.string());
  WriteDataset(d, root.string());
}

}  // namespace budvln::env::testing_data
