// The GRO protocol's rollback on scripted probes: the test plays the policy
// (one-hot logits chosen by a script) and mirrors every action in a shadow
// env with its own ProbeMonitor, so it knows exactly where each reference
// waypoint was first reached.
#include "actors/episode_runner.h"

#include <gtest/gtest.h>

#include <functional>

#include "actor_fixture.h"

namespace budvln::actors {
namespace {

using testing::World;

struct Shadow {
  env::Env env;
  ProbeMonitor monitor;
  env::WaypointOracle oracle;
  int steps = 0;
  std::vector<int> reached_at;  // step count when each furthest waypoint was reached
  Shadow(const World& w, const Episode& e, const env::EnvConfig& c)
      : env(w.scene().navmesh, c),
        monitor(TriggerConfig{}, e.reference_path),
        oracle((env.Reset(e), &env), e.reference_path, 1) {
    monitor.Start(env.PoseRecord().position, env.pose().yaw, env.distance_to_goal());
  }
  void Apply(Action a) {
    const auto r = env.Step(a);
    monitor.Observe(steps++, a, env.PoseRecord().position, env.pose().yaw, r.distance_to_goal);
  }
};

// Drives a GRO runner: `script(shadow)` picks each action (near one-hot
// logits). Returns the rollout once the runner finishes.
Rollout DriveProbe(EpisodeRunner* runner, Shadow* shadow,
                   const std::function<Action(Shadow&)>& script) {
  std::vector<uint8_t> frame(32 * 32 * 3, 0);
  while (!runner->finished()) {
    TickInput in;
    in.pixels = frame.data();
    float logits[kNumActions] = {0, 0, 0, 0};
    if (runner->policy_reset_pending()) runner->policy_reset_done();
    if (runner->wants_policy()) {
      const Action a = script(*shadow);
      logits[static_cast<int>(a)] = 10.f;
      in.logits = logits;
      runner->Advance(in);
      if (!shadow->env.done()) shadow->Apply(a);  // the probe; group members are not mirrored
    } else {
      runner->Advance(in);
    }
  }
  return runner->TakeRollout();
}

class RollbackTest : public ::testing::Test {
 protected:
  RollbackTest() : episode_(world_.AddEpisode(1, 0, 0, 1, 2)) {}
  EpisodeRunner MakeRunner(const env::EnvConfig& c) {
    return EpisodeRunner(c, TriggerConfig{}, 32, 32, 16);
  }
  Task GroTask() { return testing::MakeTask(1, 1, Protocol::kGro); }

  World world_;
  const Episode& episode_;
};

TEST_F(RollbackTest, AnchorIsWhereTheFurthestWaypointWasFirstReached) {
  ASSERT_GE(episode_.reference_path.size(), 4u);
  env::EnvConfig c;
  EpisodeRunner runner = MakeRunner(c);
  runner.Begin(GroTask(), episode_, world_.shared_scene());
  Shadow shadow(world_, episode_, c);
  int turned = 0;
  const Rollout r = DriveProbe(&runner, &shadow, [&](Shadow& s) {
    // Follow the oracle until waypoint 2 is reached, then turn round and walk off.
    if (s.monitor.furthest_waypoint() < 2) return s.oracle.Next(&s.env);
    if (turned < 12) {
      ++turned;
      return Action::kTurnLeft;
    }
    return Action::kForward;
  });
  EXPECT_EQ(r.kind, RolloutKind::kRectification);
  EXPECT_TRUE(r.probe_end == EndReason::kOffTrack || r.probe_end == EndReason::kStall)
      << static_cast<int>(r.probe_end);
  const int anchor = shadow.monitor.first_reached_at(2);
  EXPECT_EQ(r.prefix_length, anchor);
  const Trajectory& t = r.trajectories.at(0);
  // The prefix is the probe's own (no labels); the continuation is labelled.
  for (int i = 0; i < static_cast<int>(t.steps.size()); ++i) {
    EXPECT_EQ(t.steps[i].label == Step::kNoLabel, i < anchor) << "step " << i;
  }
  EXPECT_EQ(t.steps.back().action, Action::kStop);
  EXPECT_EQ(t.metrics.success, 1.0);
  EXPECT_LT(t.metrics.distance_to_goal, 3.0);
  EXPECT_EQ(t.observations.pixels.size(), t.steps.size() * 32 * 32 * 3);

  // The continuation starts exactly at the anchor state: replay the prefix.
  env::Env replay(world_.scene().navmesh, c);
  replay.Reset(episode_);
  for (int i = 0; i < anchor; ++i) replay.Step(t.steps[i].action);
  EXPECT_EQ(t.steps[anchor].pose.position, replay.PoseRecord().position);
  EXPECT_EQ(t.steps[anchor].pose.yaw, replay.PoseRecord().yaw);
  // ... and from there the oracle's actions are the recorded ones.
  env::WaypointOracle oracle(&replay, episode_.reference_path, 3);
  for (size_t i = anchor; i < t.steps.size(); ++i) {
    const Action a = oracle.Next(&replay);
    ASSERT_EQ(a, t.steps[i].action) << "step " << i;
    replay.Step(a);
  }
}

// DAgger labels every visited state with its expert's action (Task::expert):
// replaying the executed actions, each label is what the goal-mode oracle, or
// the waypoint oracle, says at that state; the policy (always forward here)
// acted on some steps against it.
TEST_F(RollbackTest, DaggerLabelsEveryStateWithItsExpertsAction) {
  env::EnvConfig c;
  for (Expert expert : {Expert::kGoal, Expert::kWaypoints}) {
    EpisodeRunner runner = MakeRunner(c);
    Task task = testing::MakeTask(1, 1, Protocol::kDagger);
    task.dagger_beta = 0.5f;
    task.temperature = 1.f;
    task.expert = expert;
    runner.Begin(task, episode_, world_.shared_scene());
    Shadow shadow(world_, episode_, c);
    const Rollout r = DriveProbe(&runner, &shadow, [](Shadow&) { return Action::kForward; });
    ASSERT_EQ(r.kind, RolloutKind::kDagger);
    const Trajectory& t = r.trajectories.at(0);
    env::Env replay(world_.scene().navmesh, c);
    replay.Reset(episode_);
    env::WaypointOracle waypoints(&replay, episode_.reference_path, 1);
    int against = 0, experts_differ = 0;
    for (size_t i = 0; i < t.steps.size(); ++i) {
      const Action goal = env::OracleAction(&replay), along = waypoints.Next(&replay);
      const Action want = expert == Expert::kGoal ? goal : along;
      ASSERT_EQ(t.steps[i].label, static_cast<uint8_t>(want)) << "step " << i;
      against += t.steps[i].action != want;
      experts_differ += goal != along;
      replay.Step(t.steps[i].action);
    }
    EXPECT_GT(against, 0);
    EXPECT_GT(experts_differ, 0);  // so the labels tell the two experts apart
  }
}

TEST_F(RollbackTest, NoWaypointReachedRollsBackToTheStart) {
  env::EnvConfig c;
  EpisodeRunner runner = MakeRunner(c);
  runner.Begin(GroTask(), episode_, world_.shared_scene());
  Shadow shadow(world_, episode_, c);
  const Rollout r = DriveProbe(&runner, &shadow, [](Shadow&) { return Action::kTurnLeft; });
  EXPECT_EQ(r.probe_end, EndReason::kStall);
  EXPECT_EQ(r.kind, RolloutKind::kRectification);
  EXPECT_EQ(r.prefix_length, 0);
  // From the start, the continuation is the ground truth demonstration.
  std::vector<uint8_t> actions;
  for (const auto& s : r.trajectories[0].steps) actions.push_back(static_cast<uint8_t>(s.action));
  EXPECT_EQ(actions, episode_.gt_actions);
}

TEST_F(RollbackTest, FallsBackWhenTheOracleCannotProceedFromTheFurthestAnchor) {
  // Script: reach waypoint 1, dawdle, reach waypoint 2, spin. Measure how many
  // oracle steps each anchor needs, then set the step limit so that waypoint 2
  // is one step short and waypoint 1 still works.
  env::EnvConfig wide;
  wide.max_steps = 2000;
  const int dawdle = 24;
  auto script = [&](int* spun) {
    return [spun, dawdle](Shadow& s) {
      if (s.monitor.furthest_waypoint() < 1) return s.oracle.Next(&s.env);
      if (s.monitor.furthest_waypoint() < 2 && *spun < dawdle) {
        ++*spun;
        return Action::kTurnLeft;
      }
      if (s.monitor.furthest_waypoint() < 2) return s.oracle.Next(&s.env);
      return Action::kTurnRight;
    };
  };
  // Dry run of the script in a shadow to learn the anchors and their costs.
  Shadow probe(world_, episode_, wide);
  int spun = 0;
  auto pick = script(&spun);
  std::vector<env::EnvState> states(3);
  states[0] = probe.env.SaveState();
  while (probe.monitor.furthest_waypoint() < 2) {
    const int before = probe.monitor.furthest_waypoint();
    probe.Apply(pick(probe));
    if (probe.monitor.furthest_waypoint() > before) {
      states[probe.monitor.furthest_waypoint()] = probe.env.SaveState();
    }
  }
  auto cost = [&](int waypoint) {
    env::Env e(world_.scene().navmesh, wide);
    e.Reset(episode_);
    e.RestoreState(states[waypoint]);
    env::WaypointOracle o(&e, episode_.reference_path, waypoint + 1);
    int n = 0;
    while (!e.done()) {
      e.Step(o.Next(&e));
      ++n;
    }
    return n;
  };
  const int s1 = probe.monitor.first_reached_at(1), s2 = probe.monitor.first_reached_at(2);
  const int n1 = cost(1), n2 = cost(2);
  env::EnvConfig tight;
  tight.max_steps = s2 + n2 - 1;
  ASSERT_LE(s1 + n1, tight.max_steps) << "scene too small for this script";

  EpisodeRunner runner = MakeRunner(tight);
  runner.Begin(GroTask(), episode_, world_.shared_scene());
  Shadow shadow(world_, episode_, tight);
  spun = 0;
  const Rollout r = DriveProbe(&runner, &shadow, script(&spun));
  EXPECT_EQ(r.kind, RolloutKind::kRectification);
  EXPECT_EQ(r.prefix_length, s1);
  EXPECT_EQ(runner.counters().anchor_fallbacks, 1u);
  EXPECT_EQ(r.trajectories[0].metrics.success, 1.0);
}

TEST_F(RollbackTest, ASucceedingProbeStartsAGroupFromTheSameStart) {
  env::EnvConfig c;
  EpisodeRunner runner = MakeRunner(c);
  Task task = GroTask();
  task.group_size = 3;
  runner.Begin(task, episode_, world_.shared_scene());
  Shadow shadow(world_, episode_, c);
  // The probe follows the oracle (and succeeds); members are the oracle too.
  const Rollout r = DriveProbe(&runner, &shadow, [](Shadow& s) {
    return s.env.done() ? Action::kStop : s.oracle.Next(&s.env);
  });
  ASSERT_EQ(r.kind, RolloutKind::kGroup);
  ASSERT_EQ(r.trajectories.size(), 3u);
  EXPECT_EQ(r.trajectories[0].metrics.success, 1.0);
  for (const auto& t : r.trajectories) {
    EXPECT_EQ(t.positions.front(), r.trajectories[0].positions.front());
    EXPECT_FLOAT_EQ(t.temperature, task.temperature);
  }
}

}  // namespace
}  // namespace budvln::actors
