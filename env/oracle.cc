#include "env/oracle.h"

#include <cmath>

namespace budvln::env {
namespace {

double TurnRad(const Env& env) { return env.config().turn_deg * kPi / 180.0; }

}  // namespace

Action SteerAction(NavQuery* query, const AgentPose& pose, const NavPoint& target,
                   double turn_rad) {
  const std::vector<Vec3f>& path = query->Path(pose.point, target);
  if (path.empty()) return Action::kStop;
  const Vec3f& at = pose.point.position;
  const Vec3f* next = nullptr;
  for (size_t i = 1; i < path.size(); ++i) {
    const float dx = path[i][0] - at[0], dz = path[i][2] - at[2];
    if (dx * dx + dz * dz > kMinLookahead * kMinLookahead) {
      next = &path[i];
      break;
    }
  }
  if (next == nullptr) return Action::kStop;
  const float diff = WrapAngle(static_cast<double>(YawTowards(at, *next)) - pose.yaw);
  if (std::abs(diff) <= turn_rad + kAlignEpsilon) return Action::kForward;
  return diff > 0 ? Action::kTurnLeft : Action::kTurnRight;
}

Action GoalAction(NavQuery* query, const AgentPose& pose, const NavPoint& goal, double stop_radius,
                  double turn_rad) {
  if (query->GeodesicDistance(pose.point, goal) < stop_radius) return Action::kStop;
  return SteerAction(query, pose, goal, turn_rad);
}

Action OracleAction(Env* env) {
  return GoalAction(env->query(), env->pose(), env->goal(), env->config().oracle_stop_radius_m,
                    TurnRad(*env));
}

WaypointOracle::WaypointOracle(Env* env, const std::vector<Vec3d>& waypoints, size_t first)
    : given_(waypoints.size()) {
  for (size_t i = 0; i < waypoints.size(); ++i) {
    const NavPoint p = env->query()->Snap(ToFloat(waypoints[i]));
    if (!p.valid() || p.island != env->goal().island) continue;
    if (i < first) ++next_;  // dropped or not, the caller's index counts
    waypoints_.push_back(p);
    index_.push_back(i);
  }
}

Action WaypointOracle::Next(Env* env) {
  NavQuery* q = env->query();
  const AgentPose& pose = env->pose();
  const double radius = env->config().oracle_waypoint_radius_m;
  while (next_ < waypoints_.size() && q->GeodesicDistance(pose.point, waypoints_[next_]) < radius) {
    ++next_;
  }
  if (next_ >= waypoints_.size()) return OracleAction(env);
  const Action a = SteerAction(q, pose, waypoints_[next_], TurnRad(*env));
  // Standing on an unreachable waypoint: skip it rather than stop early.
  if (a == Action::kStop) {
    ++next_;
    return Next(env);
  }
  return a;
}

}  // namespace budvln::env
