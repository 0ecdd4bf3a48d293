#include "model/distributions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "model/layers.h"
#include "model_testing.h"

namespace budvln::model {
namespace {

using testing::ExpectGradient;

TEST(DistributionsTest, EntropyAndKlMatchDefinitionsAndGradients) {
  std::vector<double> x = {0.3, -1.2, 2.0, 0.1}, y = {1.0, 0.5, -0.7, 0.0};
  std::vector<double> p(4), q(4);
  Softmax<double>(4, x.data(), 1.0, p.data());
  Softmax<double>(4, y.data(), 1.0, q.data());
  double h = 0, kl = 0;
  for (int j = 0; j < 4; ++j) {
    h -= p[j] * std::log(p[j]);
    kl += p[j] * std::log(p[j] / q[j]);
  }
  EXPECT_NEAR(Entropy<double>(4, x.data()), h, 1e-12);
  EXPECT_NEAR(KlDivergence<double>(4, x.data(), y.data()), kl, 1e-12);
  EXPECT_NEAR(KlDivergence<double>(4, x.data(), x.data()), 0.0, 1e-15);
  EXPECT_GT(KlDivergence<double>(4, x.data(), y.data()), 0.0);
  // Uniform logits: entropy log 4.
  std::vector<double> u(4, 0.25);
  EXPECT_NEAR(Entropy<double>(4, u.data()), std::log(4.0), 1e-12);

  std::vector<double> dh(4, 0.0), dkl(4, 0.0);
  EntropyBackward<double>(4, x.data(), 1.0, dh.data());
  KlDivergenceBackward<double>(4, x.data(), y.data(), 1.0, dkl.data());
  ExpectGradient("entropy", x.data(), 4, dh.data(), [&] { return Entropy<double>(4, x.data()); });
  ExpectGradient("kl", x.data(), 4, dkl.data(),
                 [&] { return KlDivergence<double>(4, x.data(), y.data()); });
}

TEST(DistributionsTest, SamplingFollowsTheTemperedDistribution) {
  const float logits[4] = {1.0f, 0.0f, -0.5f, 0.5f};
  for (float temperature : {1.0f, 0.4f}) {
    std::vector<double> x(logits, logits + 4), p(4);
    Softmax<double>(4, x.data(), temperature, p.data());
    Rng rng(42);
    std::vector<int> count(4, 0);
    const int n = 40000;
    for (int i = 0; i < n; ++i) ++count[SampleCategorical(4, logits, temperature, &rng)];
    for (int j = 0; j < 4; ++j) {
      const double sd = std::sqrt(p[j] * (1 - p[j]) / n);
      EXPECT_NEAR(double(count[j]) / n, p[j], 5 * sd + 1e-4) << "t=" << temperature << " a=" << j;
    }
  }
}

TEST(DistributionsTest, GreedyAndOneDrawPerSample) {
  const float logits[4] = {0.5f, 2.0f, 2.0f, -1.0f};
  Rng rng(7), mirror(7);
  EXPECT_EQ(SampleCategorical(4, logits, 0.0f, &rng), 1);  // first maximum, no draw
  EXPECT_EQ(rng.state(), mirror.state());
  SampleCategorical(4, logits, 0.5f, &rng);
  mirror.Uniform();
  EXPECT_EQ(rng.state(), mirror.state());
  // Behaviour log-probabilities: tempered, or temperature 1 when greedy.
  float lp[4], lp1[4];
  BehaviourLogProbs(4, logits, 0.5f, lp);
  LogSoftmax<float>(4, logits, 0.5f, lp1);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(lp[j], lp1[j]);
  BehaviourLogProbs(4, logits, 0.0f, lp);
  LogSoftmax<float>(4, logits, 1.0f, lp1);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(lp[j], lp1[j]);
  // Same seed, same samples.
  Rng a(3), b(3);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(SampleCategorical(4, logits, 1.0f, &a), SampleCategorical(4, logits, 1.0f, &b));
  }
}

}  // namespace
}  // namespace budvln::model
