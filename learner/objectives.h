// The learning objectives of BudVLN and its baselines, as functions of the
// policy's logits over one trajectory. Each returns its loss and writes
// d loss / d logits, which the caller back-propagates through the model; none
// of them knows about the network or the transport.
//
//   GRPO (paper Eq. 4-6)     reward -> group advantages -> clipped surrogate
//                            - beta * KL(pi_theta || pi_ref), mean over steps
//                            and over the G trajectories of a group
//   Rectification (Eq. 7)    -alpha * sum_t w_t log pi(a*_t), over the oracle
//                            continuation only, w_t = max(floor, start *
//                            decay^(t - anchor)) (or the mean over the
//                            continuation instead of the sum)
//   IL / DAgger (VLN-CE)     sum_t w_t CE_t / sum_t w_t, w_t = inflection weight
//
// Conventions. Logits are row-major [T x 4] floats (kNumActions = 4). All
// arithmetic is in double; gradients are written as float. `scale` multiplies
// both the returned loss and the gradient (the caller uses it to average over
// groups / batch), so losses of several trajectories can simply be summed.
//
// Choices the paper leaves open (docs/design.md, "Objectives"):
//  * The ratio rho compares the current policy and the behaviour policy at the
//    same temperature, learner.ratio_temperature: by default the temperature
//    the group was sampled at. The actor records every group member's
//    log-probabilities (the greedy probe's too) at that temperature, so rho = 1
//    exactly when the weights did not change; at another temperature the
//    recorded ones are converted (BehaviourLogProbAt), which is exact.
//  * The KL term is the exact KL between the two categorical distributions at
//    learner.kl_temperature (1 by default: the policies themselves), at every
//    step of the trajectory.
//  * A group whose rewards are all equal has zero advantages and carries no
//    signal; it is reported as degenerate and the caller skips and counts it.
//
// Thread safety: pure functions; safe from any thread.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/records.h"

namespace budvln::learner {

struct GrpoParams {
  double success_bonus = 2.0;        // C_succ
  double spl_weight = 1.0;           // lambda
  double distance_cost = 1.0 / 6.0;  // C_dist, per metre of remaining geodesic distance
  double clip_epsilon = 0.2;         // epsilon of the clipped surrogate
  double kl_beta = 0.04;             // beta
  double advantage_epsilon = 1e-6;   // eps in (R - mean) / (std + eps)
  // Weight of the entropy bonus: the loss subtracts entropy_coef * H_t, the
  // entropy of the policy (temperature 1) at each step. 0: none (the paper).
  double entropy_coef = 0.0;
  // Temperature of both policies in the ratio; 0: the group's sampling
  // temperature (the caller resolves it and passes it to GrpoTrajectoryLoss).
  double ratio_temperature = 0.0;
  double kl_temperature = 1.0;  // of both policies in KL(pi_theta || pi_ref)
};

// R = 1[success] * (C_succ + lambda * SPL) - C_dist * d_remain. A non-finite
// remaining distance (goal unreachable from where the agent stopped) is
// charged as `max_distance`.
double GrpoReward(const EpisodeMetrics& metrics, const GrpoParams& params,
                  double max_distance = 30.0);

struct GroupAdvantages {
  std::vector<double> advantages;  // one per trajectory
  bool degenerate = false;         // all rewards equal: no signal
  double mean = 0, std = 0;        // of the rewards (population std)
};
GroupAdvantages ComputeAdvantages(std::span<const double> rewards, double epsilon);

struct GrpoStepStats {
  double loss = 0;           // scaled loss of the trajectory
  double surrogate = 0;      // mean clipped surrogate (unscaled)
  double kl = 0;             // mean KL(pi_theta || pi_ref) (unscaled)
  double entropy = 0;        // mean entropy of pi_theta (unscaled)
  double clipped_steps = 0;  // steps whose gradient the clip removed
  double mean_ratio = 0;
};

// One trajectory of a group. `logits`, `ref_logits`: [T x 4]; `actions`: T;
// `behaviour_logp`: log-probability of the taken action under the behaviour
// policy at `temperature` (> 0), the ratio's temperature. Loss = -scale *
// mean_t(min(rho A, clip(rho) A) - beta KL_t + entropy_coef H_t), KL_t at
// params.kl_temperature. Writes scale * d loss / d logits into `dlogits`
// ([T x 4]).
GrpoStepStats GrpoTrajectoryLoss(std::span<const float> logits, std::span<const float> ref_logits,
                                 std::span<const uint8_t> actions,
                                 std::span<const float> behaviour_logp, double advantage,
                                 double temperature, const GrpoParams& params, double scale,
                                 std::span<float> dlogits);

// The behaviour policy's log-probability of `action` at `temperature`, from
// its log-probabilities `recorded` at `recorded_temperature` (both > 0):
// log softmax(z / T) = log softmax((T_rec / T) log softmax(z / T_rec)), since
// a log-softmax differs from its logits by a constant.
double BehaviourLogProbAt(std::span<const float> recorded, double recorded_temperature,
                          double temperature, int action);

struct RectParams {
  double alpha = 1.0;   // weight of the rectification loss
  double start = 1.0;   // w at the anchor (the first oracle step)
  double decay = 0.95;  // w_t = max(floor, start * decay^(t - prefix_length))
  double floor = 0.0;
  // The weight of an oracle STOP step; negative: the decayed weight of its
  // position, like every other step (the paper's rule).
  double stop_weight = -1.0;
  // How the weighted terms combine: their sum (the paper's Eq. 7) or their
  // mean over the continuation's steps.
  enum class Combine : uint8_t { kSum, kMean };
  Combine combine = Combine::kSum;
};

// Weights of the steps of a rectification sample whose oracle labels are
// `labels` (one per step): 0 on the prefix [0, prefix_length), on the
// continuation max(floor, start * decay^(t - prefix)), or stop_weight at a
// STOP label when that is >= 0. Not divided by anything (see Combine).
std::vector<double> RectificationWeights(std::span<const uint8_t> labels, int prefix_length,
                                         const RectParams& params);

// Weighted cross-entropy over the continuation: loss = -scale * alpha *
// sum_t w_t log softmax(logits_t)[labels_t], divided by the number of
// continuation steps under Combine::kMean. Prefix steps get zero gradient.
double RectificationLoss(std::span<const float> logits, std::span<const uint8_t> labels,
                         int prefix_length, const RectParams& params, double scale,
                         std::span<float> dlogits);

// VLN-CE inflection weights: `inflection_weight` at step 0 and wherever the
// label differs from the previous label, 1 elsewhere.
std::vector<double> InflectionWeights(std::span<const uint8_t> labels, double inflection_weight);

// sum_t w_t CE(logits_t, labels_t) / sum_t w_t, times scale. Steps whose
// label is Step::kNoLabel are skipped.
double WeightedCrossEntropy(std::span<const float> logits, std::span<const uint8_t> labels,
                            std::span<const double> weights, double scale,
                            std::span<float> dlogits);

// log softmax(logits / temperature) of one row of 4.
void LogSoftmax(const float* logits, double temperature, double* out);

}  // namespace budvln::learner
