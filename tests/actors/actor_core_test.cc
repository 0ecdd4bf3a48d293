#include "actors/actor_core.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "actor_core_fixture.h"
#include "members.h"

namespace budvln::actors {
namespace {

// ActorCore sums runner counters over RunnerCounters' field list: it must
// name every member (tests/testing/members.h).
TEST(RunnerCounters, EveryMemberIsInItsFieldList) {
  EXPECT_EQ(static_cast<size_t>(ListedFields<RunnerCounters>()),
            budvln::testing::MemberCount<RunnerCounters>());
}

TEST_F(ActorCoreTest, DemoFollowsTheGroundTruth) {
  auto actor = Make(2, &one_);
  const auto tasks = Tasks(Protocol::kDemo);
  const auto rollouts = actor->Run(tasks);
  ASSERT_FALSE(tasks.empty());
  ASSERT_EQ(rollouts.size(), tasks.size()) << "every task answered, once";
  for (const Rollout& r : rollouts) {
    ASSERT_EQ(r.kind, RolloutKind::kDemo);
    const Trajectory& t = r.trajectories[0];
    std::vector<uint8_t> actions;
    for (const auto& s : t.steps) {
      EXPECT_EQ(s.label, static_cast<uint8_t>(s.action));
      actions.push_back(static_cast<uint8_t>(s.action));
    }
    // The same episode's ground truth (recorded by the same oracle).
    Episode ep = world_.Lookup()("train", r.episode_id);
    EXPECT_EQ(actions, ep.gt_actions);
    EXPECT_EQ(t.metrics.success, 1.0);
  }
}

TEST_F(ActorCoreTest, DaggerWithBetaOneReproducesTheDemo) {
  auto actor = Make(2, &one_);
  auto demo_tasks = Tasks(Protocol::kDemo);
  auto dagger_tasks = Tasks(Protocol::kDagger);
  for (auto& t : dagger_tasks) {
    t.dagger_beta = 1.f;
    t.expert = Expert::kWaypoints;  // the demonstrations' oracle
  }
  const auto demos = actor->Run(demo_tasks);
  const auto dagger = actor->Run(dagger_tasks);
  ASSERT_FALSE(demo_tasks.empty());
  ASSERT_EQ(demos.size(), demo_tasks.size());
  ASSERT_EQ(dagger.size(), dagger_tasks.size());
  for (size_t i = 0; i < demos.size(); ++i) {
    const auto& a = demos[i].trajectories[0].steps;
    const auto& b = dagger[i].trajectories[0].steps;
    ASSERT_EQ(a.size(), b.size());
    for (size_t s = 0; s < a.size(); ++s) {
      EXPECT_EQ(a[s].action, b[s].action);
      EXPECT_EQ(a[s].label, b[s].label);
    }
    EXPECT_EQ(demos[i].trajectories[0].observations.pixels,
              dagger[i].trajectories[0].observations.pixels);
  }
}

TEST_F(ActorCoreTest, GroupHasGTrajectoriesFromOneStartProbeFirstAndGreedy) {
  auto actor = Make(3, &one_);
  const auto tasks = Tasks(Protocol::kGro);
  const auto rollouts = actor->Run(tasks);
  ASSERT_FALSE(tasks.empty());
  ASSERT_EQ(rollouts.size(), tasks.size()) << "every task answered, once";
  for (const Rollout& r : rollouts) {
    ASSERT_EQ(r.kind, RolloutKind::kGroup);
    ASSERT_EQ(r.trajectories.size(), 3u);
    for (const auto& t : r.trajectories) {
      EXPECT_EQ(t.positions.front(), r.trajectories[0].positions.front());
    }
    // The probe is greedy: every action is the mode of its recorded distribution.
    for (const auto& s : r.trajectories[0].steps) {
      const auto& lp = s.logprobs;
      EXPECT_EQ(static_cast<int>(s.action),
                static_cast<int>(std::max_element(lp.begin(), lp.end()) - lp.begin()));
    }
  }
}

// For every kind of input: the rollout's frames (RGB, 16-bit depth, or
// both) turned into the learner's input give the log-probabilities the actor
// recorded, so what the actor's policy saw is what the rollout carries.
class ActorInputsTest : public ActorCoreTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(ActorInputsTest, RecordedLogProbsEqualTheModelsRecomputation) {
  auto actor = Make(4, &one_, GetParam());
  const auto tasks = Tasks(Protocol::kGro);
  const auto rollouts = actor->Run(tasks);
  ASSERT_FALSE(tasks.empty());
  ASSERT_EQ(rollouts.size(), tasks.size()) << "every task answered, once";
  const model::Policy& policy = actor->policy();
  const bool rgb = policy.config().uses_rgb(), depth = policy.config().uses_depth();
  int checked = 0;
  std::set<uint16_t> depths;
  for (const Rollout& r : rollouts) {
    const Episode& ep = world_.Lookup()("train", r.episode_id);
    for (const Trajectory& t : r.trajectories) {
      const int T = static_cast<int>(t.steps.size());
      const Observations& o = t.observations;
      constexpr size_t kPlane = 32 * 32;
      ASSERT_EQ(o.pixels.size(), rgb ? T * kPlane * 3 : 0u);
      ASSERT_EQ(o.depth.size(), depth ? T * kPlane : 0u);
      depths.insert(o.depth.begin(), o.depth.end());
      std::vector<float> input(size_t(T) * policy.frame_size());
      std::vector<int32_t> actions(static_cast<size_t>(T));
      for (int s = 0; s < T; ++s) {
        model::FrameToInput(rgb ? &o.pixels[s * kPlane * 3] : nullptr,
                            depth ? &o.depth[s * kPlane] : nullptr, 32, 32,
                            &input[size_t(s) * policy.frame_size()]);
        actions[s] = static_cast<int32_t>(t.steps[s].action);
      }
      model::TrajectoryBatch<float> batch;
      batch.T_len = T;
      batch.B = 1;
      batch.lengths = &T;
      batch.obs.pixels = input.data();
      batch.actions = actions.data();
      batch.tokens = ep.instruction_tokens.data();
      batch.token_stride = static_cast<int>(ep.instruction_tokens.size());
      model::Policy::Cache cache;
      std::vector<float> logits(size_t(T) * kNumActions);
      policy.Forward(one_, batch, &cache, logits.data());
      for (int s = 0; s < T; ++s) {
        const float* z = &logits[size_t(s) * kNumActions];
        double m = -INFINITY, sum = 0;
        for (int k = 0; k < kNumActions; ++k) m = std::max(m, double(z[k]) / t.temperature);
        for (int k = 0; k < kNumActions; ++k) sum += std::exp(z[k] / t.temperature - m);
        for (int k = 0; k < kNumActions; ++k) {
          const double lp = z[k] / t.temperature - m - std::log(sum);
          ASSERT_NEAR(t.steps[s].logprobs[k], lp, 1e-4) << "step " << s;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 0) << "no log-probability was compared";
  // Rendered depth, not a constant: walls near and far.
  if (depth) {
    EXPECT_GT(depths.size(), 100u);
  }
}

INSTANTIATE_TEST_SUITE_P(Inputs, ActorInputsTest, ::testing::Values("rgb", "depth", "rgbd"));

TEST_F(ActorCoreTest, EvalCarriesMetricsAndNoObservations) {
  auto actor = Make(2, &one_);
  const auto tasks = Tasks(Protocol::kEval);
  const auto rollouts = actor->Run(tasks);
  ASSERT_FALSE(tasks.empty());
  ASSERT_EQ(rollouts.size(), tasks.size()) << "every task answered, once";
  for (const Rollout& r : rollouts) {
    ASSERT_EQ(r.kind, RolloutKind::kEval);
    const Trajectory& t = r.trajectories[0];
    EXPECT_EQ(t.observations.kind, ObsKind::kNone);
    EXPECT_EQ(t.positions.size(), t.steps.size() + 1);
    EXPECT_EQ(t.metrics.steps_taken, static_cast<int>(t.steps.size()));
  }
}

// Blind evaluations (data.eval_blind): what is hidden no longer changes what
// the policy does, and what is not hidden still does.
std::vector<Rollout> RunBlind(ActorCore* actor, std::vector<int64_t> episodes, Blind blind) {
  std::vector<Task> tasks;
  for (int64_t e : episodes) {
    Task t = MakeTask(200 + tasks.size(), e, Protocol::kEval, 11);
    t.temperature = 0.f;
    t.blind = blind;
    tasks.push_back(t);
  }
  return actor->Run(tasks);
}

TEST_F(ActorCoreTest, AVisionBlindPolicyActsTheSameWhateverItFaces) {
  auto actor = Make(2, &one_);
  // Episodes 1 and 3: the same instruction, different rooms and headings.
  const auto blind = RunBlind(actor.get(), {1, 3}, Blind::kVision);
  EXPECT_EQ(blind[0].trajectories[0].steps[0].logprobs, blind[1].trajectories[0].steps[0].logprobs);
  const auto seeing = RunBlind(actor.get(), {1, 3}, Blind::kNone);
  EXPECT_NE(seeing[0].trajectories[0].steps[0].logprobs,
            seeing[1].trajectories[0].steps[0].logprobs);
}

TEST_F(ActorCoreTest, AnInstructionBlindPolicyActsTheSameWhateverItIsTold) {
  // Episode 5: episode 1 with its words reversed (same length).
  world_.AddEpisode(5, 0, 0, 1, 2).instruction_tokens = {5, 4, 3, 2, 0, 0};
  auto actor = Make(2, &one_);
  const auto blind = RunBlind(actor.get(), {1, 5}, Blind::kInstruction);
  const Trajectory &a = blind[0].trajectories[0], &b = blind[1].trajectories[0];
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].action, b.steps[i].action) << "step " << i;
    EXPECT_EQ(a.steps[i].logprobs, b.steps[i].logprobs) << "step " << i;
  }
  const auto told = RunBlind(actor.get(), {1, 5}, Blind::kNone);
  EXPECT_NE(told[0].trajectories[0].steps[0].logprobs, told[1].trajectories[0].steps[0].logprobs);
}

TEST_F(ActorCoreTest, AnUnknownEpisodeIsAnsweredAndCounted) {
  auto actor = Make(1, &one_);
  Task bad = MakeTask(9, 999, Protocol::kEval);
  const auto rollouts = actor->Run({bad});
  ASSERT_EQ(rollouts.size(), 1u);
  EXPECT_EQ(rollouts[0].task_id, 9u);
  EXPECT_TRUE(rollouts[0].trajectories.empty());
  EXPECT_EQ(actor->counters().failed_tasks, 1u);
}

}  // namespace
}  // namespace budvln::actors
