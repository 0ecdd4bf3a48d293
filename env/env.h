// Env: one agent in one scene following one episode, with VLN-CE semantics.
//
//   Reset(episode) -> Step(action) ... -> done (STOP or step limit) -> Metrics()
//                       |  SaveState() / RestoreState(): exact snapshots
//
// The navmesh is shared and read-only; everything mutable (pose, step count,
// metric accumulators, Detour scratch in the NavQuery) belongs to this Env,
// so many Envs step in parallel over one NavMesh without locks.
// Determinism: Step() depends only on the state and the action, so stepping
// on from a restored state reproduces the original continuation bit for bit.
//
// Thread safety: an Env is not thread-safe; use each from one thread at a
// time. Errors: Reset() throws budvln::Error naming the episode when its start
// or goal is off the navmesh or the goal is unreachable; stepping a finished
// episode or restoring a state of another episode is a programming error
// (CHECK).
#pragma once

#include <memory>
#include <vector>

#include "core/records.h"
#include "env/env_config.h"
#include "env/metrics.h"
#include "env/motion.h"
#include "env/nav_query.h"

namespace budvln::env {

struct StepResult {
  bool collided = false;  // a forward move that was clamped by a wall
  bool done = false;
  EndReason reason = EndReason::kStop;  // meaningful when done
  double distance_to_goal = 0;          // geodesic, after the action
};

// Everything that changes while an episode runs (a value; copy freely).
struct EnvState {
  int64_t episode_id = 0;
  AgentPose pose;
  bool done = false;
  EndReason end_reason = EndReason::kStop;
  EpisodeTracker tracker;
};

class Env {
 public:
  Env(std::shared_ptr<const NavMesh> navmesh, const EnvConfig& config);

  // Starts `episode` at its start pose (snapped to the navmesh). The ground
  // truth for nDTW is episode.gt_locations, or the reference path when the
  // episode has none. Throws Error (see above).
  void Reset(const Episode& episode);
  // As Reset(), but starting from `start` instead of the episode's start.
  void Reset(const Episode& episode, const AgentPose& start);

  // Applies one action. CHECKs that the episode is not done.
  StepResult Step(Action action);

  EnvState SaveState() const { return state_; }
  // Restores a state saved from this Env during the current episode.
  void RestoreState(const EnvState& state);

  const AgentPose& pose() const { return state_.pose; }
  // The pose as a rollout record stores it.
  Pose PoseRecord() const { return {state_.pose.point.position, state_.pose.yaw}; }
  bool done() const { return state_.done; }
  EndReason end_reason() const { return state_.end_reason; }
  int32_t steps() const { return state_.tracker.steps_taken; }
  double distance_to_goal() const { return state_.tracker.distance_to_goal; }
  double l_star() const { return state_.tracker.l_star; }
  const NavPoint& goal() const { return goal_; }
  int64_t episode_id() const { return state_.episode_id; }
  const std::vector<Vec3d>& positions() const { return state_.tracker.positions; }
  const std::vector<Vec3d>& gt_locations() const { return gt_; }

  // The episode's metrics so far (final once done()).
  EpisodeMetrics Metrics() const { return state_.tracker.Compute(gt_, rules_); }

  const EnvConfig& config() const { return config_; }
  // This Env's query object (for the oracle and callers on the same thread).
  NavQuery* query() { return &query_; }

 private:
  double DistanceToGoal(const NavPoint& p);

  EnvConfig config_;
  MetricRules rules_;
  NavQuery query_;
  NavPoint goal_;
  std::vector<Vec3d> gt_;
  EnvState state_;
  bool has_episode_ = false;
};

// Float position of a dataset point, and back.
inline Vec3f ToFloat(const Vec3d& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}
inline Vec3d ToDouble(const Vec3f& v) { return {v[0], v[1], v[2]}; }

}  // namespace budvln::env
