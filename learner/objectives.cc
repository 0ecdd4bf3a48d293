#include "learner/objectives.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace budvln::learner {

namespace {
constexpr int kA = kNumActions;
}  // namespace

void LogSoftmax(const float* logits, double temperature, double* out) {
  double m = -INFINITY;
  for (int j = 0; j < kA; ++j) m = std::max(m, logits[j] / temperature);
  double sum = 0;
  for (int j = 0; j < kA; ++j) sum += std::exp(logits[j] / temperature - m);
  const double lse = m + std::log(sum);
  for (int j = 0; j < kA; ++j) out[j] = logits[j] / temperature - lse;
}

double GrpoReward(const EpisodeMetrics& m, const GrpoParams& p, double max_distance) {
  const double d = std::isfinite(m.distance_to_goal) ? m.distance_to_goal : max_distance;
  const double bonus = m.success > 0.5 ? p.success_bonus + p.spl_weight * m.spl : 0.0;
  return bonus - p.distance_cost * d;
}

GroupAdvantages ComputeAdvantages(std::span<const double> rewards, double epsilon) {
  BUDVLN_CHECK(!rewards.empty());
  GroupAdvantages g;
  const double n = static_cast<double>(rewards.size());
  for (double r : rewards) g.mean += r;
  g.mean /= n;
  double var = 0;
  for (double r : rewards) var += (r - g.mean) * (r - g.mean);
  g.std = std::sqrt(var / n);
  g.degenerate =
      std::all_of(rewards.begin(), rewards.end(), [&](double r) { return r == rewards.front(); });
  g.advantages.resize(rewards.size(), 0.0);
  if (!g.degenerate) {
    for (size_t i = 0; i < rewards.size(); ++i) {
      g.advantages[i] = (rewards[i] - g.mean) / (g.std + epsilon);
    }
  }
  return g;
}

GrpoStepStats GrpoTrajectoryLoss(std::span<const float> logits, std::span<const float> ref_logits,
                                 std::span<const uint8_t> actions,
                                 std::span<const float> behaviour_logp, double advantage,
                                 double temperature, const GrpoParams& params, double scale,
                                 std::span<float> dlogits) {
  const size_t steps = actions.size();
  BUDVLN_CHECK_EQ(logits.size(), steps * kA);
  BUDVLN_CHECK_EQ(ref_logits.size(), steps * kA);
  BUDVLN_CHECK_EQ(behaviour_logp.size(), steps);
  BUDVLN_CHECK_EQ(dlogits.size(), steps * kA);
  BUDVLN_CHECK_GT(temperature, 0.0);
  BUDVLN_CHECK_GT(steps, 0u);
  GrpoStepStats stats;
  const double per_step = scale / static_cast<double>(steps);
  const double lo = 1.0 - params.clip_epsilon, hi = 1.0 + params.clip_epsilon;
  for (size_t t = 0; t < steps; ++t) {
    const float* z = &logits[t * kA];
    float* g = &dlogits[t * kA];
    const int a = actions[t];
    BUDVLN_CHECK_LT(a, kA);

    // Surrogate: min(rho A, clip(rho) A) with rho = pi_tau(a) / b_tau(a).
    double logp_tau[kA];
    LogSoftmax(z, temperature, logp_tau);
    const double rho = std::exp(logp_tau[a] - behaviour_logp[t]);
    const double clipped = std::clamp(rho, lo, hi);
    const double unclipped_term = rho * advantage, clipped_term = clipped * advantage;
    // The gradient flows through rho when the unclipped term is the minimum.
    const bool through_rho = unclipped_term <= clipped_term;
    stats.surrogate += std::min(unclipped_term, clipped_term);
    stats.mean_ratio += rho;
    if (!through_rho) stats.clipped_steps += 1;

    // KL(p || q) at the KL temperature, p = pi_theta, q = pi_ref; the
    // entropy of pi_theta at temperature 1.
    const double kl_tau = params.kl_temperature;
    double logp_kl[kA], logq[kA], logp[kA];
    LogSoftmax(z, kl_tau, logp_kl);
    LogSoftmax(&ref_logits[t * kA], kl_tau, logq);
    LogSoftmax(z, 1.0, logp);
    double kl = 0, entropy = 0;
    for (int j = 0; j < kA; ++j) {
      kl += std::exp(logp_kl[j]) * (logp_kl[j] - logq[j]);
      entropy -= std::exp(logp[j]) * logp[j];
    }
    stats.kl += kl;
    stats.entropy += entropy;

    // loss_t = -(surrogate_t - beta * kl_t) * per_step
    for (int j = 0; j < kA; ++j) {
      double d = 0;
      if (through_rho) {
        // d rho / d z_j = rho * (1[j = a] - p_tau_j) / tau
        const double dz = rho * ((j == a ? 1.0 : 0.0) - std::exp(logp_tau[j])) / temperature;
        d -= advantage * dz;
      }
      // d KL / d z_j = p_j * (log p_j - log q_j - KL) / tau_kl
      d += params.kl_beta * std::exp(logp_kl[j]) * (logp_kl[j] - logq[j] - kl) / kl_tau;
      // d (-c H) / d z_j = c * p_j * (log p_j + H)
      if (params.entropy_coef != 0) {
        d += params.entropy_coef * std::exp(logp[j]) * (logp[j] + entropy);
      }
      g[j] = static_cast<float>(d * per_step);
    }
  }
  const double n = static_cast<double>(steps);
  stats.loss = -(stats.surrogate - params.kl_beta * stats.kl) * per_step;
  if (params.entropy_coef != 0) stats.loss -= params.entropy_coef * stats.entropy * per_step;
  stats.surrogate /= n;
  stats.kl /= n;
  stats.entropy /= n;
  stats.mean_ratio /= n;
  return stats;
}

double BehaviourLogProbAt(std::span<const float> recorded, double recorded_temperature,
                          double temperature, int action) {
  BUDVLN_CHECK_EQ(recorded.size(), static_cast<size_t>(kA));
  BUDVLN_CHECK_GT(recorded_temperature, 0.0);
  BUDVLN_CHECK_GT(temperature, 0.0);
  BUDVLN_CHECK(action >= 0 && action < kA);
  float scaled[kA];
  for (int j = 0; j < kA; ++j) {
    scaled[j] = static_cast<float>(recorded[j] * (recorded_temperature / temperature));
  }
  double out[kA];
  LogSoftmax(scaled, 1.0, out);
  return out[action];
}

std::vector<double> RectificationWeights(std::span<const uint8_t> labels, int prefix_length,
                                         const RectParams& params) {
  const int steps = static_cast<int>(labels.size());
  BUDVLN_CHECK_GE(prefix_length, 0);
  BUDVLN_CHECK_LE(prefix_length, steps);
  std::vector<double> w(labels.size(), 0.0);
  double v = params.start;
  for (int t = prefix_length; t < steps; ++t, v *= params.decay) {
    const size_t i = static_cast<size_t>(t);
    const bool stop = labels[i] == static_cast<uint8_t>(Action::kStop);
    w[i] = stop && params.stop_weight >= 0 ? params.stop_weight : std::max(params.floor, v);
  }
  return w;
}

namespace {

// Adds scale * w * d CE / d z into g and returns w * CE.
double CrossEntropyRow(const float* z, int label, double w, double scale, float* g) {
  double logp[kA];
  LogSoftmax(z, 1.0, logp);
  for (int j = 0; j < kA; ++j) {
    g[j] = static_cast<float>(scale * w * (std::exp(logp[j]) - (j == label ? 1.0 : 0.0)));
  }
  return -w * logp[label];
}

}  // namespace

double RectificationLoss(std::span<const float> logits, std::span<const uint8_t> labels,
                         int prefix_length, const RectParams& params, double scale,
                         std::span<float> dlogits) {
  const int steps = static_cast<int>(labels.size());
  BUDVLN_CHECK_EQ(logits.size(), labels.size() * kA);
  BUDVLN_CHECK_EQ(dlogits.size(), labels.size() * kA);
  for (int t = prefix_length; t < steps; ++t) {
    BUDVLN_CHECK_LT(labels[static_cast<size_t>(t)], kA)
        << "continuation step " << t << " has no oracle label";
  }
  const std::vector<double> w = RectificationWeights(labels, prefix_length, params);
  std::fill(dlogits.begin(), dlogits.end(), 0.f);
  const int continuation = steps - prefix_length;
  const double k =
      scale * params.alpha *
      (params.combine == RectParams::Combine::kMean && continuation > 0 ? 1.0 / continuation : 1.0);
  double loss = 0;
  for (int t = prefix_length; t < steps; ++t) {
    const size_t i = static_cast<size_t>(t);
    loss += CrossEntropyRow(&logits[i * kA], labels[i], w[i], k, &dlogits[i * kA]);
  }
  return k * loss;
}

std::vector<double> InflectionWeights(std::span<const uint8_t> labels, double inflection_weight) {
  std::vector<double> w(labels.size(), 1.0);
  for (size_t t = 0; t < labels.size(); ++t) {
    if (t == 0 || labels[t] != labels[t - 1]) w[t] = inflection_weight;
  }
  return w;
}

double WeightedCrossEntropy(std::span<const float> logits, std::span<const uint8_t> labels,
                            std::span<const double> weights, double scale,
                            std::span<float> dlogits) {
  BUDVLN_CHECK_EQ(logits.size(), labels.size() * kA);
  BUDVLN_CHECK_EQ(weights.size(), labels.size());
  BUDVLN_CHECK_EQ(dlogits.size(), labels.size() * kA);
  std::fill(dlogits.begin(), dlogits.end(), 0.f);
  double wsum = 0;
  for (size_t t = 0; t < labels.size(); ++t) {
    if (labels[t] != Step::kNoLabel) wsum += weights[t];
  }
  if (wsum <= 0) return 0.0;
  double loss = 0;
  for (size_t t = 0; t < labels.size(); ++t) {
    if (labels[t] == Step::kNoLabel) continue;
    BUDVLN_CHECK_LT(labels[t], kA);
    loss += CrossEntropyRow(&logits[t * kA], labels[t], weights[t], scale / wsum, &dlogits[t * kA]);
  }
  return scale * loss / wsum;
}

}  // namespace budvln::learner
