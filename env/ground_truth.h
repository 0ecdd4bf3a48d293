// Ground truth of an episode by our own env: the oracle following the
// reference path's waypoints in order (as VLN-CE's ground truth was made),
// and the check that a dataset's ground truth replays in our env.
//
// Thread safety: uses the caller's Env (one per thread).
#pragma once

#include <string>

#include "core/records.h"
#include "env/env.h"

namespace budvln::env {

// Resets `env` to `episode`, follows its reference path with the
// WaypointOracle until the episode ends, and stores gt_actions,
// gt_locations and gt_forward_steps in `episode` (locations are the
// positions where they changed, start included). Returns false (and leaves
// the ground truth empty) if the oracle did not STOP within the step limit.
// Throws Error like Env::Reset.
bool RecordGroundTruth(Env* env, Episode* episode);

struct ReplayReport {
  bool ok = false;
  std::string problem;         // why not ok, one line
  double max_deviation_m = 0;  // largest distance between replayed and gt location
  int32_t replayed_steps = 0;
};

// Replays episode.gt_actions in `env` and compares the positions where the
// agent moved with gt_locations (within `tolerance_m`).
ReplayReport ReplayGroundTruth(Env* env, const Episode& episode, double tolerance_m);

}  // namespace budvln::env
