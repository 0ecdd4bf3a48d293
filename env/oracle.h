// The oracle: VLN-CE's shortest-path follower (docs/reference.md "The task").
//
// From any pose it takes the next point of the geodesic path to its target,
// turns (left or right, whichever is shorter) until the heading is within one
// turn increment of the direction to that point, then moves forward; in goal
// mode it calls STOP once the geodesic distance to the goal is below the stop
// radius. WaypointOracle follows a list of waypoints in order (VLN-CE's
// ground truth followed the reference path), switching to the next waypoint
// once within the waypoint radius, and ends in goal mode.
//
// Because the answer depends only on the pose (and, for waypoints, the index
// of the next waypoint), the oracle labels any visited state (DAgger) and
// continues from any restored state (rectification).
//
// Thread safety: stateless functions and a value class; they use the caller's
// NavQuery (one per thread), usually Env::query().
#pragma once

#include <cstddef>
#include <vector>

#include "core/records.h"
#include "env/env.h"

namespace budvln::env {

// Two headings closer than one turn increment plus this (radians) count as
// aligned (habitat-lab's epsilon).
inline constexpr double kAlignEpsilon = 1e-6;
// Path points closer than this to the agent (m, horizontal) are passed over
// when choosing the direction to steer.
inline constexpr float kMinLookahead = 1e-3f;

// The action that steers from `pose` toward `target` along the geodesic path
// (never STOP). Returns STOP only when the target is unreachable or the agent
// already stands on it.
Action SteerAction(NavQuery* query, const AgentPose& pose, const NavPoint& target, double turn_rad);

// Goal mode: STOP within `stop_radius` of `goal`, else SteerAction.
Action GoalAction(NavQuery* query, const AgentPose& pose, const NavPoint& goal, double stop_radius,
                  double turn_rad);

// The oracle's action for an Env's current state, in goal mode, with the
// Env's config (oracle_stop_radius_m, turn_deg).
Action OracleAction(Env* env);

class WaypointOracle {
 public:
  // Waypoints (e.g. an episode's reference path) are snapped to the env's
  // navmesh; points that do not snap or lie on another island than the goal
  // are dropped. Following starts at the first kept waypoint whose index in
  // `waypoints` is `first` or later (indices are the caller's, whatever was
  // dropped before them).
  WaypointOracle(Env* env, const std::vector<Vec3d>& waypoints, size_t first = 0);

  // The next action from the Env's current state; advances past every
  // waypoint within oracle_waypoint_radius_m (geodesic) first. After the last
  // waypoint it steers to the Env's goal and stops as in goal mode.
  Action Next(Env* env);

  // The index in the constructor's `waypoints` of the waypoint it steers to
  // next; that list's size once past the last.
  size_t next_waypoint() const { return next_ < index_.size() ? index_[next_] : given_; }
  // Waypoints kept (those that snapped onto the goal's island).
  size_t num_waypoints() const { return waypoints_.size(); }

 private:
  std::vector<NavPoint> waypoints_;  // kept, in order
  std::vector<size_t> index_;        // each kept waypoint's index in the caller's list
  size_t given_ = 0;                 // the caller's list's size
  size_t next_ = 0;                  // into waypoints_
};

}  // namespace budvln::env
