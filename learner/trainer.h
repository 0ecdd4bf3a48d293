// Trainer: turns accepted rollouts into one optimizer step of the policy.
//
//   rollouts (K instructions)
//     -> sequences: every trajectory with its loss kind and coefficients
//        (GRPO: advantage from the group's rewards; rectification: prefix
//        length; demo / DAgger: inflection weights)
//     -> chunks of <= max_batch_trajectories padded sequences
//        -> policy Forward (and the frozen reference's, for the KL term)
//        -> objectives.h: loss and d loss / d logits per sequence
//        -> policy Backward, gradients summed over chunks
//     -> gradient norm check (non-finite or > explode_grad_norm: rejected,
//        weights unchanged) -> AdamW step
//
// The loss of an update is the mean over its contributing instructions of
// each instruction's loss: a GRPO group's (1/G) sum_i (1/T_i) sum_t (...), a
// rectification's alpha * sum_t w_t CE_t, a demo's or DAgger trajectory's
// weighted mean CE. Degenerate groups (all rewards equal) contribute nothing
// and are counted. Chunks are processed in a fixed order and the model's
// reductions are ordered, so an update is bitwise reproducible for any thread
// count.
//
// Thread safety: not thread-safe; one Trainer per learner. The policy it owns
// may be read (e.g. copied for broadcast) between updates.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/records.h"
#include "learner/learner_config.h"
#include "model/adamw.h"
#include "model/policy.h"
#include "model/threads.h"

namespace budvln::learner {

// The instruction tokens of an episode (zero padded), as the dataset has them.
using TokenLookup =
    std::function<const std::vector<int32_t>&(const std::string& split, int64_t episode_id)>;

struct UpdateStats {
  bool applied = false;  // false: rejected (non-finite or exploding gradient), or no signal
  std::string rejected_reason;
  int instructions = 0;  // contributing instructions
  int groups = 0, degenerate_groups = 0, rectifications = 0, demos = 0, dagger = 0;
  int untrainable = 0;           // kEval answers to training tasks (nothing to train on)
  int64_t trajectory_steps = 0;  // steps through forward + backward
  double loss = 0;               // total
  double loss_grpo = 0, loss_rect = 0, loss_il = 0;  // contributions to the total
  double kl = 0;                                     // mean over GRPO steps
  double clip_fraction = 0;                          // of GRPO steps
  double mean_ratio = 0;
  double reward_mean = 0, reward_std = 0;  // over GRPO trajectories
  double advantage_abs_mean = 0;
  double grad_norm = 0, lr = 0;
};

class Trainer {
 public:
  // `policy` is trained; `reference` (may be null when kl_beta == 0) is the
  // frozen pi_ref of the KL term. Both must share the architecture.
  Trainer(const LearnerConfig& config, const model::AdamWOptions& optim,
          std::unique_ptr<model::Policy> policy, std::unique_ptr<model::Policy> reference,
          const model::Threads* threads);

  // One optimizer step over the rollouts (accepted by the RolloutInbox).
  UpdateStats Update(std::span<const Rollout> rollouts, const TokenLookup& tokens);

  // The losses and d loss / d logits of one update, without stepping: for
  // tests that compare against hand computations.
  UpdateStats ComputeGradients(std::span<const Rollout> rollouts, const TokenLookup& tokens,
                               std::vector<float>* grads);

  model::Policy& policy() { return *policy_; }
  const model::Policy& policy() const { return *policy_; }
  model::AdamW& optimizer() { return optimizer_; }
  const model::AdamW& optimizer() const { return optimizer_; }

 private:
  struct Sequence;
  void RunChunk(std::span<const Sequence> chunk, const TokenLookup& tokens,
                std::vector<float>* grads, UpdateStats* stats);

  LearnerConfig config_;
  GrpoParams grpo_;
  RectParams rect_;
  std::unique_ptr<model::Policy> policy_;
  std::unique_ptr<model::Policy> reference_;
  const model::Threads* threads_;
  model::AdamW optimizer_;
  // Reused buffers.
  model::Policy::Cache cache_, ref_cache_;
  model::Workspace<float> workspace_;  // Backward's scratch
  std::vector<float> logits_, ref_logits_, dlogits_, obs_;
  std::vector<int32_t> actions_, lengths_, tokens_;
  std::vector<float> grads_;
  double grpo_step_count_ = 0;  // GRPO steps of the current update (for the means)
};

}  // namespace budvln::learner
