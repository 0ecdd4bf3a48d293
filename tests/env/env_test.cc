#include "env/env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "env/sample_scenes.h"

namespace budvln::env {
namespace {

std::shared_ptr<const NavMesh> Mesh(const Scene& s) { return NavMesh::Build(s, NavMeshConfig{}); }

Episode MakeEpisode(int64_t id, Vec3d start, Vec3d goal, double yaw = 0) {
  Episode e;
  e.episode_id = id;
  e.start_position = start;
  e.start_rotation = QuaternionFromYaw(yaw);
  e.goal_position = goal;
  e.reference_path = {start, goal};
  return e;
}

TEST(Motion, QuaternionAndHeadingConventions) {
  // Yaw 0 faces -Z; +90 degrees (a left turn) faces -X.
  const Vec3f h0 = Heading(0);
  EXPECT_NEAR(h0[2], -1, 1e-6);
  const Vec3f h90 = Heading(static_cast<float>(kPi / 2));
  EXPECT_NEAR(h90[0], -1, 1e-6);
  for (double yaw : {0.0, 0.3, -2.0, 3.0}) {
    EXPECT_NEAR(YawFromQuaternion(QuaternionFromYaw(yaw)), yaw, 1e-6);
  }
  EXPECT_NEAR(YawTowards({0, 0, 0}, {-1, 0, 0}), kPi / 2, 1e-6);
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-6);
  EXPECT_GT(WrapAngle(-kPi), 0);
}

TEST(Env, ForwardMovesOneStepAndTurnsChangeOnlyTheYaw) {
  Env env(Mesh(StraightCorridor(10, 1)), EnvConfig{});
  // Facing +X: yaw -90 degrees.
  env.Reset(MakeEpisode(1, {1, 0, 0.5}, {9, 0, 0.5}, -kPi / 2));
  const Vec3f p0 = env.pose().point.position;
  StepResult r = env.Step(Action::kForward);
  EXPECT_FALSE(r.collided);
  EXPECT_NEAR(env.pose().point.position[0] - p0[0], 0.25, 1e-5);
  EXPECT_NEAR(r.distance_to_goal, 8.0 - 0.25, 0.02);
  const float yaw = env.pose().yaw;
  r = env.Step(Action::kTurnLeft);
  EXPECT_NEAR(env.pose().yaw - yaw, 15 * kPi / 180, 1e-6);
  EXPECT_FALSE(r.collided);
  EXPECT_EQ(env.positions().size(), 2u);
  EXPECT_EQ(env.steps(), 2);
}

TEST(Env, SlidesAlongAWallHitAtFortyFiveDegrees) {
  Env env(Mesh(TwoRooms(4, 0)), EnvConfig{});
  // The north wall's navmesh boundary: where a point on the wall snaps to.
  const float boundary_z = env.query()->Snap({2, 0, 0}).position[2];
  env.Reset(MakeEpisode(2, {2, 0, boundary_z + 0.05}, {2, 0, 3}, kPi / 4));
  const Vec3f p0 = env.pose().point.position;
  const StepResult r = env.Step(Action::kForward);
  EXPECT_TRUE(r.collided);
  const Vec3f p1 = env.pose().point.position;
  // Slid west along the wall: the full x component of the step, and stopped
  // at the boundary in z.
  EXPECT_NEAR(p1[0], p0[0] - 0.25 * std::sin(kPi / 4), 2e-3);
  EXPECT_NEAR(p1[2], boundary_z, 2e-3);
  const double moved = std::hypot(p1[0] - p0[0], p1[2] - p0[2]);
  EXPECT_LT(moved, 0.25 - 1e-3);
  EXPECT_GT(moved, 0.17);
  // Head-on into the wall: no movement at all, still a collision.
  env.Reset(MakeEpisode(3, {2, 0, boundary_z}, {2, 0, 3}, 0));
  const Vec3f q0 = env.pose().point.position;
  EXPECT_TRUE(env.Step(Action::kForward).collided);
  EXPECT_NEAR(env.pose().point.position[2], q0[2], 1e-4);
}

TEST(Env, StopEndsTheEpisodeAndTheStepLimitFails) {
  EnvConfig config;
  config.max_steps = 5;
  Env env(Mesh(StraightCorridor(10, 1)), config);
  env.Reset(MakeEpisode(4, {1, 0, 0.5}, {9, 0, 0.5}));
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(env.Step(Action::kTurnLeft).done);
  const StepResult r = env.Step(Action::kTurnLeft);
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.reason, EndReason::kStepLimit);
  EXPECT_EQ(env.Metrics().steps_taken, 5);
  EXPECT_EQ(env.Metrics().success, 0);
  env.Reset(MakeEpisode(5, {8, 0, 0.5}, {9, 0, 0.5}));
  const StepResult s = env.Step(Action::kStop);
  EXPECT_TRUE(s.done);
  EXPECT_EQ(s.reason, EndReason::kStop);
  EXPECT_EQ(env.Metrics().success, 1);
  EXPECT_EQ(env.Metrics().steps_taken, 1);  // STOP counts
}

TEST(Env, SuccessNeedsStopStrictlyWithinThreeMetres) {
  Env env(Mesh(StraightCorridor(12, 1)), EnvConfig{});
  // Exactly 3.0 m: not a success.
  env.Reset(MakeEpisode(6, {6, 0, 0.5}, {9, 0, 0.5}));
  EXPECT_EQ(env.l_star(), 3.0);
  env.Step(Action::kStop);
  EXPECT_EQ(env.Metrics().distance_to_goal, 3.0);
  EXPECT_EQ(env.Metrics().success, 0);
  EXPECT_EQ(env.Metrics().oracle_success, 0);
  // 2.999 m: success, SPL 1 (no motion, L* = path length... = 0 < L*).
  env.Reset(MakeEpisode(7, {6.001, 0, 0.5}, {9, 0, 0.5}));
  EXPECT_LT(env.l_star(), 3.0);
  env.Step(Action::kStop);
  EXPECT_EQ(env.Metrics().success, 1);
  EXPECT_EQ(env.Metrics().spl, 1);
  EXPECT_EQ(env.Metrics().oracle_success, 1);  // at the start
  // Within 3 m at the start, then walk away without STOP: oracle success
  // stays, success does not.
  env.Reset(MakeEpisode(8, {7, 0, 0.5}, {9, 0, 0.5}, kPi / 2));  // faces -X
  for (int i = 0; i < 12; ++i) env.Step(Action::kForward);
  const EpisodeMetrics m = env.Metrics();
  EXPECT_EQ(m.oracle_success, 1);
  EXPECT_EQ(m.success, 0);
  EXPECT_NEAR(m.oracle_navigation_error, 2.0, 1e-5);
  EXPECT_NEAR(m.distance_to_goal, 5.0, 1e-4);
  EXPECT_NEAR(m.path_length, 3.0, 1e-4);
}

TEST(Env, ResetRejectsUnreachableAndOffMeshEpisodes) {
  Env env(Mesh(TwoRooms(4, 0)), EnvConfig{});
  try {
    env.Reset(MakeEpisode(42, {2, 0, 2}, {6, 0, 2}));
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("episode 42"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unreachable"), std::string::npos) << e.what();
  }
  EXPECT_THROW(env.Reset(MakeEpisode(43, {50, 0, 50}, {2, 0, 2})), Error);
  EXPECT_THROW(env.Reset(MakeEpisode(44, {2, 0, 2}, {50, 0, 50})), Error);
  EXPECT_THROW(env.Reset(MakeEpisode(45, {NAN, 0, 2}, {2, 0, 2})), Error);
}

bool SameState(const EnvState& a, const EnvState& b) {
  const EpisodeTracker& x = a.tracker;
  const EpisodeTracker& y = b.tracker;
  return a.pose == b.pose && a.done == b.done && a.end_reason == b.end_reason &&
         x.distance_to_goal == y.distance_to_goal &&
         x.min_distance_to_goal == y.min_distance_to_goal && x.path_length == y.path_length &&
         x.steps_taken == y.steps_taken && x.oracle_success == y.oracle_success &&
         x.called_stop == y.called_stop && x.positions == y.positions;
}

TEST(Env, SaveRestoreReproducesTwoHundredStepsBitForBit) {
  EnvConfig config;
  config.max_steps = 1000;
  Env env(Mesh(RoomGrid(2, 5, 4)), config);
  env.Reset(MakeEpisode(9, {2, 0, 2}, {18, 0, 6}));
  Rng rng(1234);
  auto random_action = [&] { return static_cast<Action>(1 + rng.UniformInt(3)); };
  for (int i = 0; i < 50; ++i) env.Step(random_action());
  const EnvState saved = env.SaveState();
  const Rng::State rng_saved = rng.state();
  std::vector<EnvState> first;
  int collisions = 0;
  for (int i = 0; i < 200; ++i) {
    collisions += env.Step(random_action()).collided;
    first.push_back(env.SaveState());
  }
  EXPECT_GT(collisions, 0);  // the walk touched walls, so sliding is exercised
  env.RestoreState(saved);
  rng.set_state(rng_saved);
  for (int i = 0; i < 200; ++i) {
    env.Step(random_action());
    ASSERT_TRUE(SameState(env.SaveState(), first[i])) << "step " << i;
  }
}

}  // namespace
}  // namespace budvln::env
