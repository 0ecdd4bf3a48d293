#include "env/env.h"

#include <cmath>
#include <utility>

#include "core/error.h"

namespace budvln::env {

Env::Env(std::shared_ptr<const NavMesh> navmesh, const EnvConfig& config)
    : config_(config),
      rules_{config.success_distance_m, config.ndtw_threshold_m},
      query_(std::move(navmesh)) {}

void Env::Reset(const Episode& episode) {
  const NavPoint start = query_.Snap(ToFloat(episode.start_position));
  if (!start.valid()) {
    Fail("episode {}: start_position [{}, {}, {}] is not on the navmesh", episode.episode_id,
         episode.start_position[0], episode.start_position[1], episode.start_position[2]);
  }
  Reset(episode, AgentPose{start, WrapAngle(YawFromQuaternion(episode.start_rotation))});
}

void Env::Reset(const Episode& episode, const AgentPose& start_pose) {
  AgentPose start = start_pose;
  if (!start.point.valid()) start.point = query_.Snap(start.point.position);
  if (!start.point.valid()) Fail("episode {}: the start is not on the navmesh", episode.episode_id);
  const NavPoint goal = query_.Snap(ToFloat(episode.goal_position));
  if (!goal.valid()) {
    Fail("episode {}: goals[0].position [{}, {}, {}] is not on the navmesh", episode.episode_id,
         episode.goal_position[0], episode.goal_position[1], episode.goal_position[2]);
  }
  const double l_star = query_.GeodesicDistance(start.point, goal);
  if (!std::isfinite(l_star)) {
    Fail("episode {}: the goal is unreachable from the start (navmesh islands {} and {})",
         episode.episode_id, start.point.island, goal.island);
  }
  goal_ = goal;
  gt_ = episode.gt_locations.empty() ? episode.reference_path : episode.gt_locations;
  state_ = EnvState{};
  state_.episode_id = episode.episode_id;
  state_.pose = start;
  state_.tracker.Reset(ToDouble(start.point.position), l_star, rules_);
  has_episode_ = true;
}

double Env::DistanceToGoal(const NavPoint& p) { return query_.GeodesicDistance(p, goal_); }

StepResult Env::Step(Action action) {
  BUDVLN_CHECK(has_episode_) << "Step() before Reset()";
  BUDVLN_CHECK(!state_.done) << "Step() on a finished episode " << state_.episode_id;
  const MotionResult m = ApplyAction(&query_, state_.pose, action, config_);
  const bool moved = m.pose.point.position != state_.pose.point.position;
  state_.pose = m.pose;
  // Turns and STOP leave the position, hence the distance, unchanged.
  const double d = moved ? DistanceToGoal(m.pose.point) : state_.tracker.distance_to_goal;
  state_.tracker.Record(ToDouble(m.pose.point.position), d, action == Action::kStop, rules_);
  if (action == Action::kStop) {
    state_.done = true;
    state_.end_reason = EndReason::kStop;
  } else if (state_.tracker.steps_taken >= config_.max_steps) {
    state_.done = true;
    state_.end_reason = EndReason::kStepLimit;
  }
  return StepResult{m.collided, state_.done, state_.end_reason, d};
}

void Env::RestoreState(const EnvState& state) {
  BUDVLN_CHECK(has_episode_) << "RestoreState() before Reset()";
  BUDVLN_CHECK_EQ(state.episode_id, state_.episode_id) << "state of another episode";
  state_ = state;
}

}  // namespace budvln::env
