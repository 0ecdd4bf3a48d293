// The dataset tools python/module.cc exposes besides VecEnv: the VLN-CE
// metrics of an R2R leaderboard predictions file, and one rendered view.
//
// Thread safety: pure functions of their arguments (they load what they
// need through the SceneCache given).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/records.h"
#include "env/dataset.h"
#include "env/env_config.h"
#include "env/metrics.h"
#include "env/render/render_config.h"
#include "env/scene_cache.h"

namespace budvln::python {

// The metrics of each predicted episode as VLN-CE computes them from an
// agent's path: each position snapped to the navmesh, the geodesic
// distance to the goal after every step, success when the last entry stops
// within env.success_distance_m, nDTW against the episode's gt locations
// (or its reference path). Throws Error naming the episode when it is not
// in `dataset` or its path is empty.
std::map<int64_t, EpisodeMetrics> PredictionMetrics(const env::Dataset& dataset,
                                                    const env::Predictions& predictions,
                                                    const env::EnvConfig& config,
                                                    env::SceneCache* scenes);

// One view of `scene_id` from `pose`: rgb (height x width x 3) and depth
// (height x width). Throws Error for a scene that cannot be loaded.
struct View {
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
};
View RenderPose(env::SceneCache* scenes, const std::string& scene_id, const Pose& pose,
                const env::RenderConfig& config);

}  // namespace budvln::python
