#include "learner/trainer.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace budvln::learner {

namespace {
constexpr int kA = kNumActions;
}  // namespace

struct Trainer::Sequence {
  enum class Kind { kGrpo, kRect, kCrossEntropy };
  const Rollout* rollout = nullptr;
  const Trajectory* trajectory = nullptr;
  Kind kind = Kind::kCrossEntropy;
  double advantage = 0;  // kGrpo
  double scale = 1;      // share of the update's loss
  int length() const { return static_cast<int>(trajectory->steps.size()); }
};

Trainer::Trainer(const LearnerConfig& config, const model::AdamWOptions& optim,
                 std::unique_ptr<model::Policy> policy, std::unique_ptr<model::Policy> reference,
                 const model::Threads* threads)
    : config_(config),
      grpo_(GrpoParamsOf(config)),
      rect_(RectParamsOf(config)),
      policy_(std::move(policy)),
      reference_(std::move(reference)),
      threads_(threads),
      optimizer_(optim, policy_->params()) {
  BUDVLN_CHECK(threads_ != nullptr);
  if (reference_ != nullptr) {
    BUDVLN_CHECK_EQ(reference_->params().ArchHash(), policy_->params().ArchHash());
  }
}

UpdateStats Trainer::ComputeGradients(std::span<const Rollout> rollouts, const TokenLookup& tokens,
                                      std::vector<float>* grads) {
  UpdateStats stats;
  grpo_step_count_ = 0;
  // 1. Sequences and their coefficients. Count the contributing instructions
  //    first: each one's loss enters the update with weight 1 / K'.
  std::vector<Sequence> seqs;
  std::vector<double> group_rewards;
  struct Planned {
    const Rollout* r;
    std::vector<double> advantages;  // groups
  };
  std::vector<Planned> planned;
  for (const Rollout& r : rollouts) {
    switch (r.kind) {
      case RolloutKind::kGroup: {
        std::vector<double> rewards;
        for (const auto& t : r.trajectories) rewards.push_back(GrpoReward(t.metrics, grpo_));
        const GroupAdvantages adv = ComputeAdvantages(rewards, grpo_.advantage_epsilon);
        if (adv.degenerate) {
          ++stats.degenerate_groups;
          continue;
        }
        ++stats.groups;
        group_rewards.insert(group_rewards.end(), rewards.begin(), rewards.end());
        planned.push_back({&r, adv.advantages});
        break;
      }
      case RolloutKind::kRectification:
        ++stats.rectifications;
        planned.push_back({&r, {}});
        break;
      case RolloutKind::kDemo:
        ++stats.demos;
        planned.push_back({&r, {}});
        break;
      case RolloutKind::kDagger:
        ++stats.dagger;
        planned.push_back({&r, {}});
        break;
      case RolloutKind::kEval:
        ++stats.untrainable;
        break;  // nothing to train on
    }
  }
  stats.instructions = static_cast<int>(planned.size());
  grads->assign(static_cast<size_t>(policy_->params().size()), 0.f);
  if (planned.empty()) return stats;
  const double per_instruction = 1.0 / static_cast<double>(planned.size());
  for (const Planned& p : planned) {
    const Rollout& r = *p.r;
    if (r.kind == RolloutKind::kGroup) {
      const double g = static_cast<double>(r.trajectories.size());
      for (size_t i = 0; i < r.trajectories.size(); ++i) {
        seqs.push_back(
            {&r, &r.trajectories[i], Sequence::Kind::kGrpo, p.advantages[i], per_instruction / g});
        stats.advantage_abs_mean += std::abs(p.advantages[i]);
      }
    } else {
      const auto kind = r.kind == RolloutKind::kRectification ? Sequence::Kind::kRect
                                                              : Sequence::Kind::kCrossEntropy;
      seqs.push_back({&r, &r.trajectories[0], kind, 0.0, per_instruction});
    }
  }
  if (!group_rewards.empty()) {
    double m = 0, v = 0;
    for (double x : group_rewards) m += x;
    m /= static_cast<double>(group_rewards.size());
    for (double x : group_rewards) v += (x - m) * (x - m);
    stats.reward_mean = m;
    stats.reward_std = std::sqrt(v / static_cast<double>(group_rewards.size()));
    stats.advantage_abs_mean /= static_cast<double>(group_rewards.size());
  }

  // 2. Chunks of sequences with the same observation kind, in a fixed order.
  const size_t max_b = static_cast<size_t>(config_.max_batch_trajectories);
  for (size_t begin = 0; begin < seqs.size();) {
    size_t end = begin + 1;
    const ObsKind kind = seqs[begin].trajectory->observations.kind;
    while (end < seqs.size() && end - begin < max_b &&
           seqs[end].trajectory->observations.kind == kind) {
      ++end;
    }
    RunChunk(std::span<const Sequence>(seqs).subspan(begin, end - begin), tokens, grads, &stats);
    begin = end;
  }
  stats.loss = stats.loss_grpo + stats.loss_rect + stats.loss_il;
  if (grpo_step_count_ > 0) {
    stats.kl /= grpo_step_count_;
    stats.clip_fraction /= grpo_step_count_;
    stats.mean_ratio /= grpo_step_count_;
  }
  return stats;
}

void Trainer::RunChunk(std::span<const Sequence> chunk, const TokenLookup& tokens,
                       std::vector<float>* grads, UpdateStats* stats) {
  const int B = static_cast<int>(chunk.size());
  int T = 0;
  for (const auto& s : chunk) T = std::max(T, s.length());
  const Observations& first = chunk[0].trajectory->observations;
  const bool pixels = first.kind == ObsKind::kPixels;
  BUDVLN_CHECK(first.kind != ObsKind::kNone) << "training sequences carry observations";

  // Inputs, time-major: row t * B + b.
  const int64_t frame = pixels ? policy_->frame_size() : policy_->feature_dim();
  obs_.assign(static_cast<size_t>(int64_t{T} * B * frame), 0.f);
  actions_.assign(static_cast<size_t>(T) * B, 0);
  lengths_.resize(static_cast<size_t>(B));
  size_t stride = 1;
  for (const auto& s : chunk) {
    stride = std::max(stride, tokens(s.rollout->split, s.rollout->episode_id).size());
  }
  tokens_.assign(static_cast<size_t>(B) * stride, 0);
  for (int b = 0; b < B; ++b) {
    const Trajectory& tr = *chunk[b].trajectory;
    const Observations& o = tr.observations;
    const int len = chunk[b].length();
    lengths_[b] = len;
    const size_t plane = static_cast<size_t>(o.height) * o.width;
    if (pixels) {
      const model::ModelConfig& mc = policy_->config();
      BUDVLN_CHECK(o.height == mc.image_height && o.width == mc.image_width)
          << "frames of " << o.height << "x" << o.width << " do not fit the model";
      BUDVLN_CHECK(o.pixels.empty() != mc.uses_rgb() && o.depth.empty() != mc.uses_depth())
          << "frames of other channels than model.inputs " << mc.inputs;
    } else {
      BUDVLN_CHECK_EQ(o.dim, policy_->feature_dim());
    }
    for (int t = 0; t < len; ++t) {
      float* dst = &obs_[static_cast<size_t>((int64_t{t} * B + b) * frame)];
      if (pixels) {
        const auto step = static_cast<size_t>(t);
        model::FrameToInput(o.pixels.empty() ? nullptr : &o.pixels[step * plane * 3],
                            o.depth.empty() ? nullptr : &o.depth[step * plane], o.height, o.width,
                            dst);
      } else {
        std::copy_n(&o.features[static_cast<size_t>(t) * o.dim], o.dim, dst);
      }
      actions_[static_cast<size_t>(t) * B + b] = static_cast<int32_t>(tr.steps[t].action);
    }
    const auto& tok = tokens(chunk[b].rollout->split, chunk[b].rollout->episode_id);
    std::copy(tok.begin(), tok.end(), tokens_.begin() + static_cast<int64_t>(b * stride));
  }
  model::TrajectoryBatch<float> batch;
  batch.T_len = T;
  batch.B = B;
  batch.lengths = lengths_.data();
  if (pixels) {
    batch.obs.pixels = obs_.data();
  } else {
    batch.obs.features = obs_.data();
  }
  batch.actions = actions_.data();
  batch.tokens = tokens_.data();
  batch.token_stride = static_cast<int>(stride);

  const size_t rows = static_cast<size_t>(T) * B;
  logits_.resize(rows * kA);
  policy_->Forward(*threads_, batch, &cache_, logits_.data());
  const bool any_grpo = std::any_of(chunk.begin(), chunk.end(), [](const Sequence& s) {
    return s.kind == Sequence::Kind::kGrpo;
  });
  const bool with_kl = any_grpo && grpo_.kl_beta > 0;
  if (with_kl) {
    BUDVLN_CHECK(reference_ != nullptr) << "the KL term needs a reference policy";
    ref_logits_.resize(rows * kA);
    reference_->Forward(*threads_, batch, &ref_cache_, ref_logits_.data());
  }

  // Losses per sequence; gradients scattered back to the padded layout.
  dlogits_.assign(rows * kA, 0.f);
  std::vector<float> z, zr, g, blogp;
  std::vector<uint8_t> acts, labels;
  double grpo_steps_in_chunk = 0;
  for (int b = 0; b < B; ++b) {
    const Sequence& s = chunk[b];
    const Trajectory& tr = *s.trajectory;
    const int len = s.length();
    z.resize(static_cast<size_t>(len) * kA);
    g.assign(z.size(), 0.f);
    acts.resize(static_cast<size_t>(len));
    labels.resize(static_cast<size_t>(len));
    for (int t = 0; t < len; ++t) {
      std::copy_n(&logits_[static_cast<size_t>(t * B + b) * kA], kA,
                  &z[static_cast<size_t>(t) * kA]);
      acts[t] = static_cast<uint8_t>(tr.steps[t].action);
      labels[t] = tr.steps[t].label;
    }
    stats->trajectory_steps += len;
    switch (s.kind) {
      case Sequence::Kind::kGrpo: {
        zr.resize(z.size());
        blogp.resize(static_cast<size_t>(len));
        // The actors recorded the behaviour log-probabilities at the sampling
        // temperature; a ratio at another temperature converts them.
        const bool convert = grpo_.ratio_temperature > 0 &&
                             static_cast<float>(grpo_.ratio_temperature) != tr.temperature;
        const double ratio_tau = convert ? grpo_.ratio_temperature : double{tr.temperature};
        for (int t = 0; t < len; ++t) {
          if (with_kl) {
            std::copy_n(&ref_logits_[static_cast<size_t>(t * B + b) * kA], kA,
                        &zr[static_cast<size_t>(t) * kA]);
          }
          blogp[t] = convert ? static_cast<float>(BehaviourLogProbAt(
                                   tr.steps[t].logprobs, tr.temperature, ratio_tau, acts[t]))
                             : tr.steps[t].logprobs[acts[t]];
        }
        if (!with_kl) zr = z;  // beta = 0: the KL term vanishes
        const GrpoStepStats gs =
            GrpoTrajectoryLoss(z, zr, acts, blogp, s.advantage, ratio_tau, grpo_, s.scale, g);
        stats->loss_grpo += gs.loss;
        stats->kl += gs.kl * len;
        stats->clip_fraction += gs.clipped_steps;
        stats->mean_ratio += gs.mean_ratio * len;
        grpo_steps_in_chunk += len;
        break;
      }
      case Sequence::Kind::kRect:
        stats->loss_rect +=
            RectificationLoss(z, labels, s.rollout->prefix_length, rect_, s.scale, g);
        break;
      case Sequence::Kind::kCrossEntropy: {
        const auto w = InflectionWeights(labels, config_.inflection_weight);
        stats->loss_il += WeightedCrossEntropy(z, labels, w, s.scale, g);
        break;
      }
    }
    for (int t = 0; t < len; ++t) {
      std::copy_n(&g[static_cast<size_t>(t) * kA], kA,
                  &dlogits_[static_cast<size_t>(t * B + b) * kA]);
    }
  }
  grpo_step_count_ += grpo_steps_in_chunk;
  policy_->Backward(*threads_, &workspace_, batch, cache_, dlogits_.data(), *grads);
}

UpdateStats Trainer::Update(std::span<const Rollout> rollouts, const TokenLookup& tokens) {
  UpdateStats stats = ComputeGradients(rollouts, tokens, &grads_);
  if (stats.instructions == 0) {
    stats.rejected_reason = "no instruction carried a signal";
    return stats;
  }
  stats.grad_norm = model::GradNorm(
      *threads_,
      std::span<const float>(grads_).first(static_cast<size_t>(policy_->params().num_trainable())));
  if (!std::isfinite(stats.grad_norm) || !std::isfinite(stats.loss)) {
    stats.rejected_reason = "non-finite loss or gradient";
    return stats;
  }
  if (config_.explode_grad_norm > 0 && stats.grad_norm > config_.explode_grad_norm) {
    stats.rejected_reason = "gradient norm above learner.explode_grad_norm";
    return stats;
  }
  const model::StepReport report = optimizer_.Step(*threads_, &policy_->params(), grads_);
  stats.applied = report.applied;
  stats.lr = report.lr;
  if (!report.applied) stats.rejected_reason = "optimizer rejected the step";
  return stats;
}

}  // namespace budvln::learner
