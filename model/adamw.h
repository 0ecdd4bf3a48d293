// AdamW (decoupled weight decay) over the trainable prefix of a ParamStore,
// with global gradient-norm clipping and learning-rate schedules.
//
//   g  = grad * min(1, clip / ||grad||)
//   m  = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2
//   p -= lr(t) * (m / (1 - b1^t) / (sqrt(v / (1 - b2^t)) + eps) + wd * p)   (wd on matrices)
//
// Frozen groups are outside the trainable prefix, so they are never touched.
// A step whose gradient norm is not finite changes nothing and reports it
// (the caller keeps the last good weights). The norm is summed in double
// over fixed chunks added in order: results do not depend on the thread count.
//
// Thread safety: thread-compatible (one optimizer per learner).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "model/model_config.h"
#include "model/params.h"
#include "model/threads.h"

namespace budvln::model {

enum class LrSchedule { kConstant, kWarmup, kCosine };

struct AdamWOptions {
  double lr = 3e-4, beta1 = 0.9, beta2 = 0.999, eps = 1e-8, weight_decay = 0.01;
  double grad_clip_norm = 1.0;  // 0: off
  LrSchedule schedule = LrSchedule::kConstant;
  int warmup_steps = 0;
  int total_steps = 1;  // cosine: lr reaches min_lr_ratio * lr here
  double min_lr_ratio = 0.0;
};
// From the "model.optim.*" keys, with the peak learning rate and the
// schedule's length in steps (which the training phase decides); throws
// Error on an unknown schedule name.
AdamWOptions AdamWOptionsFrom(const ModelConfig& config, double lr, int total_steps);

// Learning rate at 0-based step `step`: constant; warmup (linear from lr/W at
// step 0 to lr at step W-1, then constant); cosine (the same warmup, then
// cosine decay from lr to min_lr_ratio*lr at total_steps, constant after).
double LearningRate(const AdamWOptions& o, int64_t step);

// L2 norm of g (double accumulation in fixed chunks, in order).
double GradNorm(const Threads& th, std::span<const float> g);

struct StepReport {
  bool applied = false;  // false: the gradient was not finite, nothing changed
  double grad_norm = 0;  // before clipping
  double lr = 0;
  int64_t step = 0;  // steps applied so far
};

class AdamW {
 public:
  // Sized for the current trainable layout of `params`.
  AdamW(const AdamWOptions& options, const ParamStore<float>& params);

  // grads: slab-shaped (params->size()); only its trainable prefix is read.
  // CHECKs that the layout has not changed since construction.
  StepReport Step(const Threads& th, ParamStore<float>* params, std::span<const float> grads);

  int64_t step() const { return step_; }
  const AdamWOptions& options() const { return options_; }

  // The optimizer's state (step count and moments) for run checkpoints:
  //   "BUDVLNOP" | u32 format version | u64 layout hash | i64 step | i64 n
  //   | f32 m[n] | f32 v[n] | u64 FNV-1a 64 of every preceding byte
  // RestoreState verifies the size, magic, version, checksum and that the
  // layout (architecture and trainable groups) is the one this optimizer was
  // made for; on any mismatch it throws Error naming `source` and changes
  // nothing. Options are configuration and are not stored.
  std::string SerializeState() const;
  void RestoreState(std::string_view bytes, const std::string& source);

 private:
  AdamWOptions options_;
  uint64_t layout_version_;
  uint64_t layout_hash_;
  std::vector<float> m_, v_;
  std::vector<uint8_t> decay_;  // per trainable element
  int64_t step_ = 0;
};

}  // namespace budvln::model
