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

TEST_F(ActorCoreTest, FeatureRolloutsDoNotDependOnEnvCount) {
  const auto ref = Make(1, &one_, "features")->Run(Tasks(Protocol::kGro));
  ExpectSameRollouts(ref, Make(4, &two_, "features")->Run(Tasks(Protocol::kGro)));
  EXPECT_EQ(ref[0].trajectories[0].observations.kind, ObsKind::kFeatures);
}

}  // namespace
}  // namespace budvln::actors
