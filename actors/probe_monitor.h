// The four failure triggers of the BudVLN greedy probe (paper section 3.4,
// docs/reference.md "The BudVLN method") and the progress book-keeping the rollback needs.
//
// A ProbeMonitor watches one probe trajectory step by step. It knows the
// reference path (start, waypoints, goal) and is told, after every action,
// where the agent now is, which way it faces and its geodesic distance to the
// goal. It reports the first trigger that fires:
//
//   off-track       distance to the reference path > off_track_distance_m, or
//                   heading error > max_heading_error_deg (when farther than
//                   heading_guard_m from the path), for more than
//                   off_track_patience consecutive steps; steps inside the goal
//                   zone (success_distance_m) do not count when
//                   off_track_in_goal_zone is false
//   progress stall  no new reference waypoint reached for stall_steps steps
//   premature stop  STOP with distance to goal >= success_distance_m
//   forced stop     within success_distance_m of the goal for grace_steps
//                   steps without STOP
//
// and it records, for every waypoint, the first step at which it was reached:
// the anchor of a rectification is the state where the furthest waypoint
// reached before the failure was first reached. What "reached" means is
// `progress`: within waypoint_reached_m of the point ("reached", the paper's
// "visited"), or being nearer to it than to any other reference point, in the
// horizontal plane ("nearest", the public code's progress index); either way
// progress is the furthest index so far and never goes back.
//
// Heading error: the angle between the agent's facing direction and the
// direction from the agent to the next reference waypoint it has not reached,
// in the horizontal plane. Distances to the path are to the polyline through
// the reference points (3-D Euclidean).
//
// Thread safety: a value type; one per probe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/records.h"

namespace budvln::actors {

struct TriggerConfig {
  double off_track_distance_m = 3.0;
  double max_heading_error_deg = 120.0;
  int off_track_patience = 10;  // consecutive offending steps before firing
  int stall_steps = 60;
  double success_distance_m = 3.0;
  int forced_stop_grace_steps = 25;
  double waypoint_reached_m = 1.0;  // a reference point counts as reached within this
  double heading_guard_m = 0.0;     // heading offends only farther than this from the path
  bool off_track_in_goal_zone = true;
  std::string progress = "reached";  // "reached" or "nearest"
};
const config::Section<TriggerConfig>& TriggerConfigSection();

class ProbeMonitor {
 public:
  // `reference_path`: start, waypoints, goal (at least 2 points).
  ProbeMonitor(const TriggerConfig& config, std::vector<Vec3d> reference_path);

  // Call once with the start pose (step 0, before any action).
  void Start(const Vec3f& position, float yaw, double distance_to_goal);

  // After each action: `action` was taken at step `step` (0-based), leaving
  // the agent at position/yaw with the given geodesic distance to the goal.
  // Returns the trigger that fired, if any (kOffTrack, kStall, kPrematureStop,
  // kForcedStop); once one has fired, it keeps returning it.
  std::optional<EndReason> Observe(int step, Action action, const Vec3f& position, float yaw,
                                   double distance_to_goal);

  // The furthest reference point index reached so far (0 = the start), and
  // the number of actions taken when it was first reached (0 for the start).
  int furthest_waypoint() const { return furthest_; }
  int first_reached_at(int waypoint) const { return first_reached_at_[waypoint]; }

  // Distance from a point to the reference polyline, and the heading error
  // (radians, in [0, pi]) of an agent at `position` facing `yaw`.
  double DistanceToPath(const Vec3f& position) const;
  double HeadingError(const Vec3f& position, float yaw) const;

 private:
  void UpdateProgress(int actions_taken, const Vec3f& position);

  TriggerConfig config_;
  std::vector<Vec3d> path_;
  std::vector<int> first_reached_at_;  // -1 until reached
  int furthest_ = 0;
  bool nearest_ = false;      // progress by the nearest reference point
  int last_progress_at_ = 0;  // actions taken when a new waypoint was last reached
  int off_track_run_ = 0;
  int in_goal_zone_run_ = 0;
  std::optional<EndReason> fired_;
};

}  // namespace budvln::actors
