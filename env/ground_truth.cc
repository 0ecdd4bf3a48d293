#include "env/ground_truth.h"

#include <algorithm>
#include <cmath>

#include "env/oracle.h"

namespace budvln::env {

bool RecordGroundTruth(Env* env, Episode* episode) {
  episode->gt_actions.clear();
  episode->gt_locations.clear();
  episode->gt_forward_steps = 0;
  env->Reset(*episode);
  WaypointOracle oracle(env, episode->reference_path);
  std::vector<uint8_t> actions;
  while (!env->done()) {
    const Action a = oracle.Next(env);
    actions.push_back(static_cast<uint8_t>(a));
    env->Step(a);
  }
  if (env->end_reason() != EndReason::kStop) return false;
  episode->gt_actions = std::move(actions);
  episode->gt_locations = env->positions();
  episode->gt_forward_steps = static_cast<int32_t>(episode->gt_locations.size()) - 1;
  return true;
}

ReplayReport ReplayGroundTruth(Env* env, const Episode& episode, double tolerance_m) {
  ReplayReport r;
  env->Reset(episode);
  for (uint8_t a : episode.gt_actions) {
    if (env->done()) {
      r.problem = "the episode ended before the last gt action";
      return r;
    }
    env->Step(static_cast<Action>(a));
    ++r.replayed_steps;
  }
  const auto& got = env->positions();
  const auto& want = episode.gt_locations;
  for (size_t i = 0; i < std::min(got.size(), want.size()); ++i) {
    const double d = std::sqrt((got[i][0] - want[i][0]) * (got[i][0] - want[i][0]) +
                               (got[i][1] - want[i][1]) * (got[i][1] - want[i][1]) +
                               (got[i][2] - want[i][2]) * (got[i][2] - want[i][2]));
    r.max_deviation_m = std::max(r.max_deviation_m, d);
  }
  if (got.size() != want.size()) {
    r.problem = "replay visits " + std::to_string(got.size()) + " locations, gt has " +
                std::to_string(want.size());
    return r;
  }
  if (r.max_deviation_m > tolerance_m) {
    r.problem = "replayed locations deviate from gt by " + std::to_string(r.max_deviation_m) + " m";
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace budvln::env
