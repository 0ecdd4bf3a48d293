#include "actors/probe_monitor.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace budvln::actors {

const config::Section<TriggerConfig>& TriggerConfigSection() {
  static const auto* section =
      &(new config::Section<TriggerConfig>("actors.triggers"))
           ->Key("off_track_distance_m", &TriggerConfig::off_track_distance_m,
                 "Off-track: distance to the reference path (m) beyond which a step offends (the "
                 "paper: 3.0)",
                 {.min = 0.1})
           .Key("max_heading_error_deg", &TriggerConfig::max_heading_error_deg,
                "Off-track: heading error (degrees) beyond which a step offends (the paper: 120)",
                {.min = 0, .max = 180})
           .Key("off_track_patience", &TriggerConfig::off_track_patience,
                "Off-track fires after more than this many consecutive offending steps (the "
                "paper gives none; the public code fires on the 8th; 10 is ours, kept from the "
                "runs of docs/results.md: a turn-around of 12 steps offends on 4)",
                {.min = 0})
           .Key("stall_steps", &TriggerConfig::stall_steps,
                "Progress stall: steps without reaching a new reference waypoint (the paper: 60)",
                {.min = 1})
           .Key("success_distance_m", &TriggerConfig::success_distance_m,
                "Goal radius for premature and forced stop (m)", {.min = 0.1})
           .Key("forced_stop_grace_steps", &TriggerConfig::forced_stop_grace_steps,
                "Forced stop: steps inside the goal zone without STOP (the paper: a grace "
                "period, no length; the public code: 7 + 5; 25 is ours: on the r2r preset's "
                "train split the reference path itself takes a median of 13 actions within 3 m "
                "of the goal before its STOP and 75% take 12 or more, docs/design.md)",
                {.min = 1})
           .Key("waypoint_reached_m", &TriggerConfig::waypoint_reached_m,
                "A reference point counts as reached within this distance (m)", {.min = 0.05})
           .Key("heading_guard_m", &TriggerConfig::heading_guard_m,
                "Off-track: a heading error offends only farther than this from the reference "
                "path (m); 0: anywhere (the paper's rule; the public code: 3.0, which with "
                "off_track_distance_m 3.0 leaves the distance alone deciding)",
                {.min = 0})
           .Key("off_track_in_goal_zone", &TriggerConfig::off_track_in_goal_zone,
                "Off-track may fire within success_distance_m of the goal (the paper's rule has "
                "no exception; the public code: false, leaving the goal zone to the stop "
                "triggers)")
           .Key("progress", &TriggerConfig::progress,
                "Progress along the reference path: reached, a point counts within "
                "waypoint_reached_m (the paper: waypoints visited); nearest, the index of the "
                "reference point nearest the agent in the horizontal plane (the public code). "
                "The stall trigger and the rollback anchor follow it",
                {.choices = {"reached", "nearest"}});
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

double HorizontalDistance2(const Vec3f& p, const Vec3d& q) {
  const double dx = p[0] - q[0], dz = p[2] - q[2];
  return dx * dx + dz * dz;
}

}  // namespace

ProbeMonitor::ProbeMonitor(const TriggerConfig& config, std::vector<Vec3d> reference_path)
    : config_(config), path_(std::move(reference_path)), nearest_(config.progress == "nearest") {
  BUDVLN_CHECK_GE(path_.size(), 2u) << "a reference path has a start and a goal";
  BUDVLN_CHECK(nearest_ || config.progress == "reached")
      << "actors.triggers.progress: unknown '" << config.progress << "'";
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
  if (nearest_) {
    // The first nearest point wins a tie, so standing still never advances.
    size_t nearest = 0;
    double best = HorizontalDistance2(position, path_[0]);
    for (size_t i = 1; i < path_.size(); ++i) {
      const double d2 = HorizontalDistance2(position, path_[i]);
      if (d2 < best) {
        best = d2;
        nearest = i;
      }
    }
    if (static_cast<int>(nearest) > furthest_) {
      first_reached_at_[nearest] = actions_taken;
      furthest_ = static_cast<int>(nearest);
      last_progress_at_ = actions_taken;
    }
    return;
  }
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

  const bool in_goal_zone = distance_to_goal < config_.success_distance_m;
  const double to_path = DistanceToPath(position);
  const bool off_distance = to_path > config_.off_track_distance_m;
  const bool off_heading =
      (config_.heading_guard_m <= 0 || to_path > config_.heading_guard_m) &&
      HeadingError(position, yaw) > config_.max_heading_error_deg * M_PI / 180.0;
  const bool counts = config_.off_track_in_goal_zone || !in_goal_zone;
  off_track_run_ = counts && (off_distance || off_heading) ? off_track_run_ + 1 : 0;
  if (off_track_run_ > config_.off_track_patience) {
    fired_ = EndReason::kOffTrack;
  } else if (actions_taken - last_progress_at_ >= config_.stall_steps) {
    fired_ = EndReason::kStall;
  } else {
    in_goal_zone_run_ = in_goal_zone ? in_goal_zone_run_ + 1 : 0;
    if (in_goal_zone_run_ >= config_.forced_stop_grace_steps) fired_ = EndReason::kForcedStop;
  }
  return fired_;
}

}  // namespace budvln::actors
