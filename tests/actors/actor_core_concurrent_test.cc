// Determinism: the same tasks give bitwise-equal rollouts whatever the
// number of env copies and threads of the actor.
#include <gtest/gtest.h>

#include "actor_core_fixture.h"

namespace budvln::actors {
namespace {

void ExpectSameRollouts(const std::vector<Rollout>& a, const std::vector<Rollout>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].trajectories.size(), b[i].trajectories.size()) << "rollout " << i;
    EXPECT_EQ(a[i].kind, b[i].kind);
    EXPECT_EQ(a[i].prefix_length, b[i].prefix_length);
    for (size_t j = 0; j < a[i].trajectories.size(); ++j) {
      const Trajectory& x = a[i].trajectories[j];
      const Trajectory& y = b[i].trajectories[j];
      ASSERT_EQ(x.steps.size(), y.steps.size()) << "rollout " << i << " trajectory " << j;
      for (size_t s = 0; s < x.steps.size(); ++s) {
        ASSERT_EQ(x.steps[s].action, y.steps[s].action) << i << "/" << j << "/" << s;
        ASSERT_EQ(x.steps[s].logprobs, y.steps[s].logprobs) << i << "/" << j << "/" << s;
        ASSERT_EQ(x.steps[s].pose.position, y.steps[s].pose.position);
      }
      EXPECT_EQ(x.observations.pixels, y.observations.pixels);
      EXPECT_EQ(x.observations.features, y.observations.features);
      EXPECT_EQ(x.metrics.ndtw, y.metrics.ndtw);
    }
  }
}

TEST_F(ActorCoreTest, RolloutsDoNotDependOnEnvCountOrThreads) {
  for (Protocol p : {Protocol::kGro, Protocol::kDagger, Protocol::kEval}) {
    const auto ref = Make(1, &one_)->Run(Tasks(p));
    ExpectSameRollouts(ref, Make(4, &one_)->Run(Tasks(p)));
    ExpectSameRollouts(ref, Make(3, &two_)->Run(Tasks(p)));
  }
}

TEST_F(ActorCoreTest, HelpedGroupMembersGiveTheSequentialGroups) {
  // Two group tasks of G = 4 on 8 copies: after its probe each owner samples
  // member 1 itself and idle copies take members 2 and 3 side by side; one
  // copy samples them one after another.
  std::vector<Task> tasks = Tasks(Protocol::kGro);
  tasks.resize(2);
  for (Task& t : tasks) t.group_size = 4;
  auto sequential = Make(1, &one_);
  const auto ref = sequential->Run(tasks);
  EXPECT_EQ(sequential->counters().runners.helped_members, 0u);
  auto helped = Make(8, &two_);
  ExpectSameRollouts(ref, helped->Run(tasks));
  EXPECT_EQ(helped->counters().runners.helped_members, 4u);
  EXPECT_EQ(helped->counters().runners.groups, 2u);
  EXPECT_EQ(helped->counters().runners.episodes, 8u);
  // Every copy is free again, and the next tasks run as well.
  EXPECT_TRUE(helped->Idle());
  ExpectSameRollouts(ref, helped->Run(tasks));
  // Switched off, the copies stay idle and the groups are the same.
  ActorConfig c;
  c.envs = 8;
  c.help_groups = false;
  ActorCore off(c, testing::TinyModel(), env::EnvConfig{}, testing::SmallRender(), TriggerConfig{},
                world_.Lookup(), world_.cache(), &two_);
  ExpectSameRollouts(ref, off.Run(tasks));
  EXPECT_EQ(off.counters().runners.helped_members, 0u);
}

TEST_F(ActorCoreTest, FeatureRolloutsDoNotDependOnEnvCountAndActLikePixelOnes) {
  const auto ref = Make(1, &one_)->Run(Tasks(Protocol::kGro, ObsKind::kFeatures));
  ExpectSameRollouts(ref, Make(4, &two_)->Run(Tasks(Protocol::kGro, ObsKind::kFeatures)));
  EXPECT_EQ(ref[0].trajectories[0].observations.kind, ObsKind::kFeatures);
  // Tasks recording pixels and features side by side in one block: each
  // records what it asked for, and every action and log-probability is
  // bitwise the all-features run's (encoding first is the same arithmetic).
  auto mixed = Tasks(Protocol::kGro, ObsKind::kFeatures);
  for (size_t i = 1; i < mixed.size(); i += 2) mixed[i].observations = ObsKind::kPixels;
  const auto got = Make(4, &two_)->Run(mixed);
  ASSERT_EQ(got.size(), ref.size());
  for (size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].trajectories.size(), ref[i].trajectories.size()) << "task " << i;
    for (size_t j = 0; j < got[i].trajectories.size(); ++j) {
      const Trajectory &a = got[i].trajectories[j], &b = ref[i].trajectories[j];
      EXPECT_EQ(a.observations.kind, mixed[i].observations) << "task " << i;
      ASSERT_EQ(a.steps.size(), b.steps.size()) << "task " << i << " trajectory " << j;
      for (size_t k = 0; k < a.steps.size(); ++k) {
        EXPECT_EQ(a.steps[k].action, b.steps[k].action);
        EXPECT_EQ(a.steps[k].logprobs, b.steps[k].logprobs);
      }
    }
  }
}

}  // namespace
}  // namespace budvln::actors
