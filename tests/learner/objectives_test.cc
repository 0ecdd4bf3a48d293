#include "learner/objectives.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/rng.h"

namespace budvln::learner {
namespace {

constexpr int kA = kNumActions;

std::vector<float> RandomLogits(int steps, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> z(static_cast<size_t>(steps * kA));
  for (auto& v : z) v = static_cast<float>(rng.Normal());
  return z;
}

// Central finite differences of f at z, compared to the analytic gradient.
void ExpectGradientMatches(const std::vector<float>& z, const std::vector<float>& analytic,
                           const std::function<double(const std::vector<float>&)>& f,
                           double tol = 2e-3) {
  ASSERT_EQ(z.size(), analytic.size());
  const float h = 1e-2f;
  for (size_t i = 0; i < z.size(); ++i) {
    std::vector<float> zp = z, zm = z;
    zp[i] += h;
    zm[i] -= h;
    const double numeric = (f(zp) - f(zm)) / (2.0 * h);
    EXPECT_NEAR(analytic[i], numeric, tol * std::max(1.0, std::abs(numeric))) << "logit " << i;
  }
}

TEST(GrpoRewardTest, FollowsThePaper) {
  GrpoParams p;  // C_succ 2, lambda 1, C_dist 1/6
  EpisodeMetrics m;
  m.success = 1;
  m.spl = 0.8;
  m.distance_to_goal = 1.2;
  EXPECT_DOUBLE_EQ(GrpoReward(m, p), 2.0 + 0.8 - 1.2 / 6.0);
  m.success = 0;
  m.distance_to_goal = 6.0;
  EXPECT_DOUBLE_EQ(GrpoReward(m, p), -1.0);
  m.distance_to_goal = INFINITY;
  EXPECT_DOUBLE_EQ(GrpoReward(m, p, 30.0), -5.0);
}

TEST(AdvantagesTest, HandComputedGroup) {
  const std::vector<double> r = {1.0, 2.0, 3.0, 6.0};  // mean 3, var (4+1+0+9)/4 = 3.5
  const auto g = ComputeAdvantages(r, 0.0);
  EXPECT_FALSE(g.degenerate);
  EXPECT_DOUBLE_EQ(g.mean, 3.0);
  EXPECT_DOUBLE_EQ(g.std, std::sqrt(3.5));
  EXPECT_DOUBLE_EQ(g.advantages[0], -2.0 / std::sqrt(3.5));
  EXPECT_DOUBLE_EQ(g.advantages[3], 3.0 / std::sqrt(3.5));
  double sum = 0;
  for (double a : g.advantages) sum += a;
  EXPECT_NEAR(sum, 0.0, 1e-12);
}

TEST(AdvantagesTest, AllEqualRewardsAreDegenerate) {
  const std::vector<double> r = {2.5, 2.5, 2.5, 2.5};
  const auto g = ComputeAdvantages(r, 1e-6);
  EXPECT_TRUE(g.degenerate);
  for (double a : g.advantages) EXPECT_EQ(a, 0.0);
}

TEST(GrpoLossTest, RatioIsOneAtTheBehaviourPolicy) {
  const int steps = 5;
  const double tau = 0.4;
  auto z = RandomLogits(steps, 1);
  std::vector<uint8_t> actions = {0, 1, 2, 3, 1};
  std::vector<float> blogp(steps);
  for (int t = 0; t < steps; ++t) {
    double lp[kA];
    LogSoftmax(&z[t * kA], tau, lp);
    blogp[t] = static_cast<float>(lp[actions[t]]);
  }
  GrpoParams p;
  p.kl_beta = 0;
  std::vector<float> g(z.size());
  const auto s = GrpoTrajectoryLoss(z, z, actions, blogp, 1.5, tau, p, 1.0, g);
  EXPECT_NEAR(s.mean_ratio, 1.0, 1e-6);
  EXPECT_NEAR(s.surrogate, 1.5, 1e-6);
  EXPECT_NEAR(s.loss, -1.5, 1e-6);
  EXPECT_NEAR(s.kl, 0.0, 1e-12);
  EXPECT_EQ(s.clipped_steps, 0);
}

TEST(GrpoLossTest, GradientMatchesFiniteDifferencesWithKl) {
  const int steps = 6;
  const double tau = 0.5;
  auto z = RandomLogits(steps, 2);
  auto ref = RandomLogits(steps, 3);
  std::vector<uint8_t> actions = {1, 1, 2, 0, 3, 1};
  // Behaviour near the current policy so no step is clipped.
  std::vector<float> blogp(steps);
  for (int t = 0; t < steps; ++t) {
    double lp[kA];
    LogSoftmax(&z[t * kA], tau, lp);
    blogp[t] = static_cast<float>(lp[actions[t]] + 0.02 * (t % 2 ? 1 : -1));
  }
  GrpoParams p;
  p.kl_beta = 0.3;
  for (double adv : {1.3, -0.7}) {
    std::vector<float> g(z.size());
    const double scale = 0.25;
    const auto s = GrpoTrajectoryLoss(z, ref, actions, blogp, adv, tau, p, scale, g);
    EXPECT_EQ(s.clipped_steps, 0);
    ExpectGradientMatches(z, g, [&](const std::vector<float>& zz) {
      std::vector<float> tmp(zz.size());
      return GrpoTrajectoryLoss(zz, ref, actions, blogp, adv, tau, p, scale, tmp).loss;
    });
  }
}

// Advantage 0 leaves only beta * KL in the loss: checked against the
// definition and by finite differences at the default KL temperature (1) and
// at learner.kl_temperature = 2, where the KL differs.
TEST(GrpoLossTest, KlTermAloneMatchesItsDefinitionAndNumericDerivative) {
  const int steps = 3;
  auto z = RandomLogits(steps, 4);
  auto ref = RandomLogits(steps, 5);
  std::vector<uint8_t> actions = {0, 2, 3};
  std::vector<float> blogp(steps, 0.f);
  std::vector<double> kls;
  for (double tau : {1.0, 2.0}) {
    GrpoParams p;
    p.kl_beta = 1.0;
    p.kl_temperature = tau;
    std::vector<float> g(z.size());
    const auto s = GrpoTrajectoryLoss(z, ref, actions, blogp, 0.0, 1.0, p, 1.0, g);
    double kl = 0;
    for (int t = 0; t < steps; ++t) {
      double lp[kA], lq[kA];
      LogSoftmax(&z[t * kA], tau, lp);
      LogSoftmax(&ref[t * kA], tau, lq);
      for (int j = 0; j < kA; ++j) kl += std::exp(lp[j]) * (lp[j] - lq[j]) / steps;
    }
    EXPECT_GT(s.kl, 0.0) << tau;
    EXPECT_NEAR(s.kl, kl, 1e-9) << tau;
    EXPECT_NEAR(s.loss, s.kl, 1e-9) << tau;  // mean over steps, scale 1
    ExpectGradientMatches(z, g, [&](const std::vector<float>& zz) {
      std::vector<float> tmp(zz.size());
      return GrpoTrajectoryLoss(zz, ref, actions, blogp, 0.0, 1.0, p, 1.0, tmp).loss;
    });
    kls.push_back(s.kl);
  }
  EXPECT_GT(std::abs(kls[1] - kls[0]), 1e-3);  // the temperature matters here
}

// learner.ratio_temperature: log-probabilities recorded at the sampling
// temperature convert exactly to another one, so the ratio of unchanged
// weights is still 1 at the new temperature.
TEST(GrpoLossTest, BehaviourLogProbsConvertToTheRatiosTemperature) {
  const int steps = 4;
  auto z = RandomLogits(steps, 12);
  std::vector<uint8_t> actions = {2, 1, 0, 3};
  const double sampled_at = 0.4, ratio_at = 1.0;
  std::vector<float> blogp(steps);
  for (int t = 0; t < steps; ++t) {
    double lp[kA], want[kA];
    LogSoftmax(&z[t * kA], sampled_at, lp);
    LogSoftmax(&z[t * kA], ratio_at, want);
    const std::vector<float> recorded(lp, lp + kA);
    for (int a = 0; a < kA; ++a) {
      EXPECT_NEAR(BehaviourLogProbAt(recorded, sampled_at, ratio_at, a), want[a], 1e-5);
      EXPECT_NEAR(BehaviourLogProbAt(recorded, sampled_at, sampled_at, a), lp[a], 1e-6);
    }
    blogp[t] = static_cast<float>(BehaviourLogProbAt(recorded, sampled_at, ratio_at, actions[t]));
    EXPECT_GT(std::abs(blogp[t] - lp[actions[t]]), 1e-4);  // a real conversion
  }
  GrpoParams p;
  p.kl_beta = 0;
  std::vector<float> g(z.size());
  const auto s = GrpoTrajectoryLoss(z, z, actions, blogp, 1.0, ratio_at, p, 1.0, g);
  EXPECT_NEAR(s.mean_ratio, 1.0, 1e-5);
}

// With advantage 0 and no KL the loss is the entropy bonus alone:
// -coef * mean_t H_t, the entropy of the policy at temperature 1 (not the
// sampling temperature), and its gradient matches finite differences.
TEST(GrpoLossTest, EntropyBonusAloneMatchesNumericDerivative) {
  const int steps = 4;
  auto z = RandomLogits(steps, 8);
  auto ref = RandomLogits(steps, 9);
  std::vector<uint8_t> actions = {0, 2, 3, 1};
  std::vector<float> blogp(steps, 0.f);
  GrpoParams p;
  p.kl_beta = 0;
  p.entropy_coef = 0.5;
  std::vector<float> g(z.size());
  const auto s = GrpoTrajectoryLoss(z, ref, actions, blogp, 0.0, 0.4, p, 1.0, g);
  double h = 0;
  for (int t = 0; t < steps; ++t) {
    double lp[kA];
    LogSoftmax(&z[t * kA], 1.0, lp);
    for (int j = 0; j < kA; ++j) h -= std::exp(lp[j]) * lp[j];
  }
  EXPECT_NEAR(s.entropy, h / steps, 1e-9);
  EXPECT_NEAR(s.loss, -0.5 * h / steps, 1e-9);
  ExpectGradientMatches(z, g, [&](const std::vector<float>& zz) {
    std::vector<float> tmp(zz.size());
    return GrpoTrajectoryLoss(zz, ref, actions, blogp, 0.0, 0.4, p, 1.0, tmp).loss;
  });
}

// One step whose ratio we set exactly through the behaviour log-probability.
struct OneStep {
  std::vector<float> z = {0.3f, 1.1f, -0.4f, 0.2f};
  std::vector<uint8_t> a = {1};
  GrpoParams p;
  OneStep() { p.kl_beta = 0; }
  GrpoStepStats Run(double rho, double adv, std::vector<float>* g) {
    double lp[kA];
    LogSoftmax(z.data(), 1.0, lp);
    std::vector<float> blogp = {static_cast<float>(lp[1] - std::log(rho))};
    g->assign(4, 0.f);
    return GrpoTrajectoryLoss(z, z, a, blogp, adv, 1.0, p, 1.0, *g);
  }
};

TEST(GrpoLossTest, ClipRemovesGradientOnTheRightSide) {
  OneStep s;
  std::vector<float> g;
  auto zero = [](const std::vector<float>& v) {
    for (float x : v) {
      if (x != 0.f) return false;
    }
    return true;
  };
  // A > 0: clipped above 1 + eps, not below.
  EXPECT_EQ(s.Run(1.3, 1.0, &g).clipped_steps, 1);
  EXPECT_TRUE(zero(g));
  EXPECT_NEAR(s.Run(1.3, 1.0, &g).surrogate, 1.2, 1e-5);
  EXPECT_EQ(s.Run(0.7, 1.0, &g).clipped_steps, 0);
  EXPECT_FALSE(zero(g));
  // A < 0: clipped below 1 - eps, not above.
  EXPECT_EQ(s.Run(0.7, -1.0, &g).clipped_steps, 1);
  EXPECT_TRUE(zero(g));
  EXPECT_NEAR(s.Run(0.7, -1.0, &g).surrogate, -0.8, 1e-5);
  EXPECT_EQ(s.Run(1.3, -1.0, &g).clipped_steps, 0);
  EXPECT_FALSE(zero(g));
  // Just inside the boundary the gradient still flows.
  EXPECT_EQ(s.Run(1.19, 1.0, &g).clipped_steps, 0);
  EXPECT_EQ(s.Run(0.81, -1.0, &g).clipped_steps, 0);
}

TEST(RectificationTest, WeightsDecayFromTheAnchor) {
  RectParams p;
  p.decay = 0.5;
  const std::vector<uint8_t> labels = {9, 9, 1, 2, 1, 0};  // prefix unlabelled, ends in STOP
  EXPECT_EQ(RectificationWeights(labels, 2, p), (std::vector<double>{0, 0, 1.0, 0.5, 0.25, 0.125}));
  p.decay = 0.9;
  const std::vector<uint8_t> three = {1, 1, 0};
  EXPECT_EQ(RectificationWeights(three, 0, p)[0], 1.0);
  EXPECT_EQ(RectificationWeights(three, 3, p), (std::vector<double>{0, 0, 0}));
}

// w_t = max(floor, start * decay^t), and a STOP step weighs stop_weight when
// that is set (>= 0).
TEST(RectificationTest, StartFloorAndTheStopStepsWeight) {
  RectParams p;
  p.start = 2.0;
  p.decay = 0.5;
  p.floor = 0.3;
  const std::vector<uint8_t> labels = {9, 1, 2, 1, 1, 0};
  EXPECT_EQ(RectificationWeights(labels, 1, p), (std::vector<double>{0, 2.0, 1.0, 0.5, 0.3, 0.3}));
  p.stop_weight = 1.5;
  EXPECT_EQ(RectificationWeights(labels, 1, p), (std::vector<double>{0, 2.0, 1.0, 0.5, 0.3, 1.5}));
  p.stop_weight = 0.0;
  EXPECT_EQ(RectificationWeights(labels, 1, p).back(), 0.0);
}

// kMean divides the summed loss and its gradient by the continuation's length.
TEST(RectificationTest, TheMeanIsTheSumOverTheContinuationsSteps) {
  const int steps = 6, prefix = 2;
  const auto z = RandomLogits(steps, 9);
  const std::vector<uint8_t> labels = {Step::kNoLabel, Step::kNoLabel, 1, 3, 1, 0};
  RectParams sum, mean;
  mean.combine = RectParams::Combine::kMean;
  std::vector<float> gs(z.size()), gm(z.size());
  const double ls = RectificationLoss(z, labels, prefix, sum, 1.0, gs);
  const double lm = RectificationLoss(z, labels, prefix, mean, 1.0, gm);
  EXPECT_NEAR(lm, ls / (steps - prefix), 1e-12);
  for (size_t i = 0; i < z.size(); ++i) EXPECT_NEAR(gm[i], gs[i] / (steps - prefix), 1e-7);
  mean.stop_weight = 2.0;
  mean.floor = 0.5;
  RectificationLoss(z, labels, prefix, mean, 1.0, gm);
  ExpectGradientMatches(z, gm, [&](const std::vector<float>& zz) {
    std::vector<float> tmp(zz.size());
    return RectificationLoss(zz, labels, prefix, mean, 1.0, tmp);
  });
}

TEST(RectificationTest, PrefixCarriesNoLossAndGradientMatches) {
  const int steps = 7, prefix = 3;
  auto z = RandomLogits(steps, 6);
  std::vector<uint8_t> labels = {Step::kNoLabel, Step::kNoLabel, Step::kNoLabel, 1, 1, 2, 0};
  RectParams p;
  p.decay = 0.8;
  p.alpha = 1.0;
  std::vector<float> g(z.size());
  const double loss = RectificationLoss(z, labels, prefix, p, 1.0, g);
  for (int i = 0; i < prefix * kA; ++i) EXPECT_EQ(g[i], 0.f);
  // By hand: -sum_t w_t log p_t(label).
  double expect = 0, w = 1;
  for (int t = prefix; t < steps; ++t, w *= 0.8) {
    double lp[kA];
    LogSoftmax(&z[t * kA], 1.0, lp);
    expect -= w * lp[labels[t]];
  }
  EXPECT_NEAR(loss, expect, 1e-9);
  // Changing a prefix logit does not change the loss.
  auto z2 = z;
  z2[1] += 5.f;
  std::vector<float> g2(z.size());
  EXPECT_DOUBLE_EQ(RectificationLoss(z2, labels, prefix, p, 1.0, g2), loss);
  ExpectGradientMatches(z, g, [&](const std::vector<float>& zz) {
    std::vector<float> tmp(zz.size());
    return RectificationLoss(zz, labels, prefix, p, 1.0, tmp);
  });
}

TEST(CrossEntropyTest, InflectionWeightsLikeVlnCe) {
  const std::vector<uint8_t> labels = {1, 1, 2, 2, 1, 0};
  EXPECT_EQ(InflectionWeights(labels, 3.2), (std::vector<double>{3.2, 1, 3.2, 1, 3.2, 3.2}));
}

TEST(CrossEntropyTest, WeightedMeanAndGradient) {
  const int steps = 5;
  auto z = RandomLogits(steps, 7);
  const std::vector<uint8_t> labels = {1, 1, 3, Step::kNoLabel, 0};
  const auto w = InflectionWeights(labels, 3.2);
  std::vector<float> g(z.size());
  const double loss = WeightedCrossEntropy(z, labels, w, 1.0, g);
  double num = 0, den = 0;
  for (int t = 0; t < steps; ++t) {
    if (labels[t] == Step::kNoLabel) continue;
    double lp[kA];
    LogSoftmax(&z[t * kA], 1.0, lp);
    num -= w[t] * lp[labels[t]];
    den += w[t];
  }
  EXPECT_NEAR(loss, num / den, 1e-9);
  for (int j = 0; j < kA; ++j) EXPECT_EQ(g[3 * kA + j], 0.f);
  ExpectGradientMatches(z, g, [&](const std::vector<float>& zz) {
    std::vector<float> tmp(zz.size());
    return WeightedCrossEntropy(zz, labels, w, 1.0, tmp);
  });
}

}  // namespace
}  // namespace budvln::learner
