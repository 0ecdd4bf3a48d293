#include "env/oracle.h"

#include <gtest/gtest.h>

#include <cmath>

#include "env/sample_scenes.h"

namespace budvln::env {
namespace {

struct Case {
  const char* name;
  Scene (*make)();
  Vec3d goal;
};

Scene Corridor() { return StraightCorridor(10, 1); }
Scene LShape() { return LCorridor(6, 1); }
Scene Rooms() { return TwoRooms(4, 1); }
Scene Grid() { return RoomGrid(2, 5, 4); }

class OracleTest : public ::testing::TestWithParam<Case> {};

// From 100 random poses on the goal's island the oracle stops within its
// stop radius, which is a success.
TEST_P(OracleTest, ReachesTheGoalFromOneHundredRandomPoses) {
  const Case& c = GetParam();
  auto mesh = NavMesh::Build(c.make(), NavMeshConfig{});
  EnvConfig config;
  Env env(mesh, config);
  const uint64_t seed = HashName(c.name);
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  Rng rng(seed);
  const NavPoint goal = env.query()->Snap(ToFloat(c.goal));
  ASSERT_TRUE(goal.valid());
  Episode episode;
  episode.goal_position = c.goal;
  int total_steps = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const NavPoint start = env.query()->RandomPoint(&rng, goal.island);
    const auto yaw = static_cast<float>(rng.Uniform(-kPi, kPi));
    episode.episode_id = trial;
    env.Reset(episode, AgentPose{start, yaw});
    while (!env.done()) env.Step(OracleAction(&env));
    const EpisodeMetrics m = env.Metrics();
    ASSERT_EQ(env.end_reason(), EndReason::kStop) << "trial " << trial;
    EXPECT_LT(m.distance_to_goal, config.oracle_stop_radius_m) << "trial " << trial;
    EXPECT_EQ(m.success, 1) << "trial " << trial;
    total_steps += m.steps_taken;
  }
  EXPECT_GT(total_steps, 100);
}

INSTANTIATE_TEST_SUITE_P(Scenes, OracleTest,
                         ::testing::Values(Case{"corridor", Corridor, {9, 0, 0.5}},
                                           Case{"l_corridor", LShape, {5.5, 0, 5.5}},
                                           Case{"two_rooms", Rooms, {7, 0, 1}},
                                           Case{"room_grid", Grid, {18, 0, 6}}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Oracle, TurnsTheShorterWayAndMovesWhenAligned) {
  auto mesh = NavMesh::Build(StraightCorridor(10, 1), NavMeshConfig{});
  Env env(mesh, EnvConfig{});
  Episode e;
  e.start_position = {2, 0, 0.5};
  e.goal_position = {9, 0, 0.5};  // along +X: yaw -90 degrees
  e.start_rotation = QuaternionFromYaw(0);
  env.Reset(e);
  EXPECT_EQ(OracleAction(&env), Action::kTurnRight);
  e.start_rotation = QuaternionFromYaw(-kPi);
  env.Reset(e);
  EXPECT_EQ(OracleAction(&env), Action::kTurnLeft);
  e.start_rotation = QuaternionFromYaw(-kPi / 2 + 14 * kPi / 180);
  env.Reset(e);
  EXPECT_EQ(OracleAction(&env), Action::kForward);
  e.start_position = {8.8, 0, 0.5};
  env.Reset(e);
  EXPECT_EQ(OracleAction(&env), Action::kStop);
}

TEST(Oracle, WaypointModeVisitsTheWaypointsInOrder) {
  auto mesh = NavMesh::Build(RoomGrid(2, 5, 4), NavMeshConfig{});
  EnvConfig config;
  Env env(mesh, config);
  Episode e;
  e.start_position = {2, 0, 2};
  e.goal_position = {18, 0, 2};
  // A detour through the south row: the direct path stays in the north row.
  const std::vector<Vec3d> waypoints{{2, 0, 6}, {10, 0, 6}, {18, 0, 6}, {18, 0, 2}};
  env.Reset(e);
  WaypointOracle oracle(&env, waypoints);
  ASSERT_EQ(oracle.num_waypoints(), waypoints.size());
  std::vector<double> closest(waypoints.size(), 1e9);
  while (!env.done()) {
    env.Step(oracle.Next(&env));
    const Vec3f p = env.pose().point.position;
    for (size_t i = 0; i < waypoints.size(); ++i) {
      closest[i] = std::min(closest[i], std::hypot(p[0] - waypoints[i][0], p[2] - waypoints[i][2]));
    }
  }
  EXPECT_EQ(env.end_reason(), EndReason::kStop);
  EXPECT_EQ(env.Metrics().success, 1);
  for (size_t i = 0; i < waypoints.size(); ++i) {
    EXPECT_LT(closest[i], config.oracle_waypoint_radius_m + 0.01) << "waypoint " << i;
  }
  EXPECT_GT(env.Metrics().path_length, 16 + 8 - 1);
  // Continuing from a restored state gives the same actions.
  env.Reset(e);
  WaypointOracle a(&env, waypoints);
  for (int i = 0; i < 30; ++i) env.Step(a.Next(&env));
  const EnvState saved = env.SaveState();
  WaypointOracle b = a;
  std::vector<Action> first;
  for (int i = 0; i < 20 && !env.done(); ++i) {
    first.push_back(a.Next(&env));
    env.Step(first.back());
  }
  env.RestoreState(saved);
  for (Action expected : first) {
    const Action got = b.Next(&env);
    EXPECT_EQ(got, expected);
    env.Step(got);
  }
}

// Callers name waypoints by their index in the list they pass (the
// reference path); a waypoint that does not snap must not shift the others:
// following from index 2 starts at the list's third point even when its
// second was dropped. (Before, `first` indexed the kept points, so the
// rectification oracle started one waypoint too late after every dropped one.)
TEST(Oracle, AWaypointThatDoesNotSnapShiftsNoIndex) {
  auto mesh = NavMesh::Build(RoomGrid(2, 5, 4), NavMeshConfig{});
  EnvConfig config;
  Env env(mesh, config);
  Episode e;
  e.start_position = {2, 0, 6};
  e.goal_position = {18, 0, 2};
  const std::vector<Vec3d> waypoints{{2, 0, 6}, {100, 0, 100}, {10, 0, 6}, {18, 0, 6}, {18, 0, 2}};
  env.Reset(e);
  WaypointOracle all(&env, waypoints);
  EXPECT_EQ(all.num_waypoints(), 4u) << "the point far off the mesh snaps";
  for (size_t first : {0, 1, 2, 3, 4}) {
    WaypointOracle o(&env, waypoints, first);
    EXPECT_EQ(o.next_waypoint(), first == 1 ? 2 : first) << "first " << first;
  }
  EXPECT_EQ(WaypointOracle(&env, waypoints, 9).next_waypoint(), waypoints.size());
  // Following from index 3 goes by (18, 6) before the goal.
  WaypointOracle o(&env, waypoints, 3);
  double closest = 1e9;
  while (!env.done()) {
    env.Step(o.Next(&env));
    const Vec3f p = env.pose().point.position;
    closest = std::min(closest, std::hypot(p[0] - 18.0, p[2] - 6.0));
  }
  EXPECT_EQ(env.Metrics().success, 1);
  EXPECT_LT(closest, config.oracle_waypoint_radius_m + 0.01);
}

}  // namespace
}  // namespace budvln::env
