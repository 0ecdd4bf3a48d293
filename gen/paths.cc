#include "gen/paths.h"

#include <cmath>
#include <limits>

#include "core/error.h"
#include "env/env.h"
#include "env/motion.h"
#include "env/oracle.h"

namespace budvln::env::gen {
namespace {

// Draws allowed per requested path before the house counts as unusable.
constexpr int kDrawsPerPath = 60;
constexpr double kTwoPi = 6.283185307179586;

double Dist(const Vec3f& a, const Vec3f& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// One draw; false when rejected.
bool Draw(const House& house, const GenConfig& config, Env* env, Rng* rng, PathPlan* out) {
  NavQuery* q = env->query();
  const NavPoint start = q->RandomPoint(rng, house.floor_island);
  if (!start.valid()) return false;
  const int32_t start_room = NearestRoom(house.scene, start.position);
  const double target =
      std::clamp(config.target_geodesic_mean_m + config.target_geodesic_sd_m * rng->Normal(),
                 config.min_geodesic_m, config.max_geodesic_m);
  NavPoint goal;
  double best = std::numeric_limits<double>::infinity(), geodesic = 0;
  for (int c = 0; c < config.goal_candidates; ++c) {
    const NavPoint g = q->RandomPoint(rng, house.floor_island);
    if (!g.valid() || NearestRoom(house.scene, g.position) == start_room) continue;
    const double d = q->GeodesicDistance(start, g);
    if (!std::isfinite(d) || d < config.min_geodesic_m || d > config.max_geodesic_m) continue;
    if (std::abs(d - target) < best) best = std::abs(d - target), goal = g, geodesic = d;
  }
  if (!goal.valid()) return false;
  PathPlan p;
  if (!q->Path(start, goal, &p.geodesic_path)) return false;
  p.start = ToDouble(start.position);
  p.goal = ToDouble(goal.position);
  p.geodesic = geodesic;
  p.start_yaw = WrapAngle(rng->Uniform(0, kTwoPi));
  p.reference_path = Waypoints(p.geodesic_path, config.waypoint_spacing_m);
  p.start_room = start_room;
  p.goal_room = NearestRoom(house.scene, goal.position);

  Episode ep;
  ep.start_position = p.start;
  ep.start_rotation = QuaternionFromYaw(p.start_yaw);
  ep.goal_position = p.goal;
  ep.reference_path = p.reference_path;
  env->Reset(ep);
  WaypointOracle oracle(env, ep.reference_path);
  while (!env->done()) {
    const Action a = oracle.Next(env);
    p.gt_actions.push_back(static_cast<uint8_t>(a));
    if (a == Action::kForward) ++p.gt_forward_steps;
    env->Step(a);
  }
  const EpisodeMetrics m = env->Metrics();
  if (env->end_reason() != EndReason::kStop || m.success != 1.0) return false;
  p.gt_locations = env->positions();
  // Every forward step of the oracle must move the agent (docs/reference.md: the
  // gt file has forward_steps + 1 locations).
  if (static_cast<int32_t>(p.gt_locations.size()) != p.gt_forward_steps + 1) return false;
  *out = std::move(p);
  return true;
}

}  // namespace

std::vector<Vec3d> Waypoints(const std::vector<Vec3f>& path, double spacing) {
  std::vector<Vec3d> out;
  if (path.empty()) return out;
  out.push_back(ToDouble(path.front()));
  double next = spacing, walked = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const double len = Dist(path[i - 1], path[i]);
    while (len > 0 && walked + len >= next) {
      const double t = (next - walked) / len;
      out.push_back({path[i - 1][0] + t * (path[i][0] - path[i - 1][0]),
                     path[i - 1][1] + t * (path[i][1] - path[i - 1][1]),
                     path[i - 1][2] + t * (path[i][2] - path[i - 1][2])});
      next += spacing;
    }
    walked += len;
  }
  if (out.size() > 1 && walked - (next - spacing) < spacing / 2) out.pop_back();
  out.push_back(ToDouble(path.back()));
  return out;
}

std::vector<PathPlan> PlanPaths(const House& house, int count, const GenConfig& config,
                                const EnvConfig& env_config, Rng* rng) {
  Env env(house.navmesh, env_config);
  std::vector<PathPlan> out;
  const int max_draws = kDrawsPerPath * std::max(count, 1);
  for (int draw = 0; static_cast<int>(out.size()) < count; ++draw) {
    if (draw >= max_draws) {
      Fail("gen: house {}: only {} of {} paths found in {} draws", house.scene.id, out.size(),
           count, max_draws);
    }
    PathPlan p;
    if (Draw(house, config, &env, rng, &p)) out.push_back(std::move(p));
  }
  return out;
}

}  // namespace budvln::env::gen
