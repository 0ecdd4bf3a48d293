// Reference agents that show how hard a split is without a policy
// (docs/benchmark-dataset.md): each runs every episode in an Env and the
// VLN-CE metrics are averaged.
//
//   oracle    the waypoint-following oracle along the reference path (the
//             ground truth's agent): the ceiling
//   random    actions drawn from the train split's ground-truth action
//             frequencies (VLN-CE's "random" baseline), one Rng stream per
//             episode
//   forward   MOVE_FORWARD for the mean train number of forward steps, then
//             STOP: ignores both the instruction and the image
//
// Thread safety: RunBaselines may run concurrently with other calls that use
// the same SceneCache. Errors: scenes that cannot be loaded and episodes
// that cannot be reset throw budvln::Error.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/records.h"
#include "env/env_config.h"
#include "env/metrics.h"
#include "env/scene_cache.h"

namespace budvln::env::gen {

struct BaselinePriors {
  // Frequencies of STOP, FORWARD, LEFT, RIGHT in the train ground truth.
  std::array<double, kNumActions> action_freq{};
  int32_t forward_steps = 0;  // mean forward steps of the train ground truth, rounded
};

// The priors of a train split's episodes (with ground truth).
BaselinePriors ComputePriors(const std::vector<Episode>& train);

struct BaselineResult {
  std::string agent;
  MeanMetrics mean;
};

// Runs the three agents above on `episodes`. `seed` seeds the random agent.
std::vector<BaselineResult> RunBaselines(const std::vector<Episode>& episodes,
                                         const BaselinePriors& priors, SceneCache* scenes,
                                         const EnvConfig& env_config, uint64_t seed);

// A printable table (SR, SPL, nDTW, NE, TL, OS, steps) of the results.
std::string FormatBaselines(const std::string& split, const std::vector<BaselineResult>& results);

}  // namespace budvln::env::gen
