// R2R-like paths in a generated house: a start and a goal in different rooms
// at a geodesic distance drawn around GenConfig::target_geodesic_mean_m
// (within [min_geodesic_m, max_geodesic_m]), the reference path (start,
// waypoints about waypoint_spacing_m apart along the geodesic path, goal),
// and the ground truth of the waypoint-following oracle (env/oracle.h) run
// in an Env: its actions and locations. A path whose oracle run does not
// succeed is rejected and redrawn.
//
// Thread safety: PlanPaths is a pure function of its arguments (the House is
// only read), so houses are planned in parallel.
#pragma once

#include <cstdint>
#include <vector>

#include "core/records.h"
#include "env/env_config.h"
#include "gen/gen_config.h"
#include "gen/house.h"

namespace budvln::env::gen {

struct PathPlan {
  Vec3d start{};
  double start_yaw = 0;  // radians, docs/reference.md convention
  Vec3d goal{};
  double geodesic = 0;               // start-to-goal geodesic distance (m)
  std::vector<Vec3f> geodesic_path;  // the string-pulled path, start to goal
  std::vector<Vec3d> reference_path;
  std::vector<uint8_t> gt_actions;  // ending in STOP
  std::vector<Vec3d> gt_locations;  // gt_forward_steps + 1 of them
  int32_t gt_forward_steps = 0;
  int32_t start_room = -1, goal_room = -1;
};

// `count` paths in `house`, drawn from `rng`. Throws Error naming the house
// when too many draws are rejected (a house with no long enough paths).
std::vector<PathPlan> PlanPaths(const House& house, int count, const GenConfig& config,
                                const EnvConfig& env_config, Rng* rng);

// Points every `spacing` metres along `path` (its start and end included;
// the last interior point is dropped when closer than spacing / 2 to the end).
std::vector<Vec3d> Waypoints(const std::vector<Vec3f>& path, double spacing);

}  // namespace budvln::env::gen
