// Validation and statistics of a dataset split against our env, for
// `budvln dataset check`: every episode's start and goal must snap to one
// navmesh island of its scene, and, where the split has ground truth, the gt
// actions replayed in our env must visit the gt locations.
//
// Thread safety: uses the caller's SceneCache (thread-safe) and its own Envs.
// Errors: none thrown for bad episodes (they are reported); a scene that
// cannot be loaded is reported for each of its episodes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "env/dataset.h"
#include "env/env_config.h"
#include "env/scene_cache.h"

namespace budvln::env {

// Replayed locations may differ from gt by this much (m) by default: our
// navmesh may differ in height quantisation from the one that made the file.
inline constexpr double kDefaultReplayTolerance = 0.01;

struct DatasetCheckReport {
  std::string split;
  int64_t episodes = 0;
  int64_t failed = 0;
  std::vector<std::string> problems;  // one line each: "episode N: ..."
  int64_t scenes = 0;
  int64_t trajectories = 0;
  double mean_geodesic_m = 0;       // our L*
  double mean_file_geodesic_m = 0;  // info.geodesic_distance
  double max_geodesic_mismatch_m = 0;
  double mean_reference_length_m = 0;  // Euclidean length of reference_path
  double mean_gt_steps = 0;            // over episodes with ground truth
  double mean_instruction_words = 0;
  int64_t vocab_size = 0;
};

DatasetCheckReport CheckDataset(const Dataset& dataset, SceneCache* scenes, const EnvConfig& config,
                                double tolerance_m);

}  // namespace budvln::env
