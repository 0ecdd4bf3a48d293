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

// Two rows of five 4 m rooms, the default env, and an episode from `start`
// to `goal` in it.
struct RoomGridWorld {
  RoomGridWorld(const Vec3d& start, const Vec3d& goal) {
    e.start_position = start;
    e.goal_position = goal;
    env.Reset(e);
  }
  EnvConfig config;
  Env env{NavMesh::Build(RoomGrid(2, 5, 4), NavMeshConfig{}), config};
  Episode e;
};

// Steps `oracle` to the episode's end; returns how close (in x, z) the agent
// came to each of `points`.
std::vector<double> FollowToTheEnd(Env* env, WaypointOracle* oracle,
                                   const std::vector<Vec3d>& points) {
  std::vector<double> closest(points.size(), 1e9);
  while (!env->done()) {
    env->Step(oracle->Next(env));
    const Vec3f p = env->pose().point.position;
    for (size_t i = 0; i < points.size(); ++i) {
      closest[i] = std::min(closest[i], std::hypot(p[0] - points[i][0], p[2] - points[i][2]));
    }
  }
  return closest;
}

TEST(Oracle, WaypointModeVisitsTheWaypointsInOrder) {
  RoomGridWorld w({2, 0, 2}, {18, 0, 2});
  Env& env = w.env;
  const EnvConfig& config = w.config;
  const Episode& e = w.e;
  // A detour through the south row: the direct path stays in the north row.
  const std::vector<Vec3d> waypoints{{2, 0, 6}, {10, 0, 6}, {18, 0, 6}, {18, 0, 2}};
  WaypointOracle oracle(&env, waypoints);
  ASSERT_EQ(oracle.num_waypoints(), waypoints.size());
  const std::vector<double> closest = FollowToTheEnd(&env, &oracle, waypoints);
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
  ASSERT_GE(first.size(), 5u) << "the episode ended right after the saved state";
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
  RoomGridWorld w({2, 0, 6}, {18, 0, 2});
  Env& env = w.env;
  const std::vector<Vec3d> waypoints{{2, 0, 6}, {100, 0, 100}, {10, 0, 6}, {18, 0, 6}, {18, 0, 2}};
  WaypointOracle all(&env, waypoints);
  EXPECT_EQ(all.num_waypoints(), 4u) << "the point far off the mesh snaps";
  for (size_t first : {0, 1, 2, 3, 4}) {
    WaypointOracle o(&env, waypoints, first);
    EXPECT_EQ(o.next_waypoint(), first == 1 ? 2 : first) << "first " << first;
  }
  EXPECT_EQ(WaypointOracle(&env, waypoints, 9).next_waypoint(), waypoints.size());
  // Following from index 3 goes by (18, 6) before the goal.
  WaypointOracle o(&env, waypoints, 3);
  const double closest = FollowToTheEnd(&env, &o, {{18, 0, 6}})[0];
  EXPECT_EQ(env.Metrics().success, 1);
  EXPECT_LT(closest, w.config.oracle_waypoint_radius_m + 0.01);
}

}  // namespace
}  // namespace budvln::env
