#include "actors/probe_monitor.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace budvln::actors {

const config::Section<TriggerConfig>& TriggerConfigSection() {
  static const auto* section =
      &(new config::Section<TriggerConfig>("actors.triggers"))
           ->Key("off_track_distance_m", &TriggerConfig::off_track_distance_m,
                 "Off-track: distance to the reference path (m) beyond which a step offends",
                 {.min = 0.1})
           .Key("max_heading_error_deg", &TriggerConfig::max_heading_error_deg,
                "Off-track: heading error (degrees) beyond which a step offends",
                {.min = 0, .max = 180})
           .Key("off_track_patience", &TriggerConfig::off_track_patience,
                "Off-track fires after more than this many consecutive offending steps", {.min = 0})
           .Key("stall_steps", &TriggerConfig::stall_steps,
                "Progress stall: steps without reaching a new reference waypoint", {.min = 1})
           .Key("success_distance_m", &TriggerConfig::success_distance_m,
                "Goal radius for premature and forced stop (m)", {.min = 0.1})
           .Key("forced_stop_grace_steps", &TriggerConfig::forced_stop_grace_steps,
                "Forced stop: steps inside the goal zone without STOP", {.min = 1})
           .Key("waypoint_reached_m", &TriggerConfig::waypoint_reached_m,
                "A reference point counts as reached within this distance (m)", {.min = 0.05});
  return *section;
}

namespace {

double PointSegmentDistance(const Vec3f& p, const Vec3d& a, const Vec3d& b) {
  double ab[3], ap[3];
  double ab2 = 0, t = 0;
  for (int i = 0; i < 3; ++i) {
    ab[i] = b[i] - a[i];
    ap[i] = p[i] - a[i];
    ab2 += ab[i] * ab[i];
    t += ab[i] * ap[i];
  }
  t = ab2 > 0 ? std::clamp(t / ab2, 0.0, 1.0) : 0.0;
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = ap[i] - t * ab[i];
    d2 += d * d;
  }
  return std::sqrt(d2);
}

double Distance(const Vec3f& p, const Vec3d& q) {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) d2 += (p[i] - q[i]) * (p[i] - q[i]);
  return std::sqrt(d2);
}

}  // namespace

ProbeMonitor::ProbeMonitor(const TriggerConfig& config, std::vector<Vec3d> reference_path)
    : config_(config), path_(std::move(reference_path)) {
  BUDVLN_CHECK_GE(path_.size(), 2u) << "a reference path has a start and a goal";
  first_reached_at_.assign(path_.size(), -1);
  first_reached_at_[0] = 0;
}

double ProbeMonitor::DistanceToPath(const Vec3f& position) const {
  double best = INFINITY;
  for (size_t i = 0; i + 1 < path_.size(); ++i) {
    best = std::min(best, PointSegmentDistance(position, path_[i], path_[i + 1]));
  }
  return best;
}

double ProbeMonitor::HeadingError(const Vec3f& position, float yaw) const {
  const size_t next = std::min(static_cast<size_t>(furthest_) + 1, path_.size() - 1);
  const double dx = path_[next][0] - position[0];
  const double dz = path_[next][2] - position[2];
  if (dx * dx + dz * dz < 1e-12) return 0.0;
  // Yaw 0 faces -Z; positive yaw turns left (towards -X).
  const double fx = -std::sin(yaw), fz = -std::cos(yaw);
  const double cos_angle = (fx * dx + fz * dz) / std::sqrt(dx * dx + dz * dz);
  return std::acos(std::clamp(cos_angle, -1.0, 1.0));
}

void ProbeMonitor::UpdateProgress(int actions_taken, const Vec3f& position) {
  // Points may be skipped (reached out of order); progress is the furthest.
  for (size_t i = static_cast<size_t>(furthest_) + 1; i < path_.size(); ++i) {
    if (Distance(position, path_[i]) <= config_.waypoint_reached_m) {
      if (first_reached_at_[i] < 0) first_reached_at_[i] = actions_taken;
      furthest_ = static_cast<int>(i);
      last_progress_at_ = actions_taken;
    }
  }
}

void ProbeMonitor::Start(const Vec3f& position, float /*yaw*/, double /*distance_to_goal*/) {
  UpdateProgress(0, position);
}

std::optional<EndReason> ProbeMonitor::Observe(int step, Action action, const Vec3f& position,
                                               float yaw, double distance_to_goal) {
  if (fired_) return fired_;
  const int actions_taken = step + 1;
  if (action == Action::kStop) {
    if (!(distance_to_goal < config_.success_distance_m)) fired_ = EndReason::kPrematureStop;
    return fired_;
  }
  UpdateProgress(actions_taken, position);

  const bool off_distance = DistanceToPath(position) > config_.off_track_distance_m;
  const bool off_heading =
      HeadingError(position, yaw) > config_.max_heading_error_deg * M_PI / 180.0;
  off_track_run_ = (off_distance || off_heading) ? off_track_run_ + 1 : 0;
  if (off_track_run_ > config_.off_track_patience) {
    fired_ = EndReason::kOffTrack;
  } else if (actions_taken - last_progress_at_ >= config_.stall_steps) {
    fired_ = EndReason::kStall;
  } else {
    in_goal_zone_run_ = distance_to_goal < config_.success_distance_m ? in_goal_zone_run_ + 1 : 0;
    if (in_goal_zone_run_ >= config_.forced_stop_grace_steps) fired_ = EndReason::kForcedStop;
  }
  return fired_;
}

}  // namespace budvln::actors
