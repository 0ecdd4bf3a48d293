// TrainingSession's configuration: the pretrain.* and data.* sections, and
// what the data.*_blind choices hide from the policy.
#include <string>
#include <vector>

#include "learner/session.h"

namespace budvln::learner {

const config::Section<PretrainConfig>& PretrainConfigSection() {
  using C = PretrainConfig;
  static const auto* section =
      &(new config::Section<C>("pretrain"))
           ->Key("updates", &C::updates, "IL optimizer steps of the pretraining phase", {.min = 0})
           .Key("instructions_per_update", &C::instructions_per_update,
                "Demonstrations per IL update", {.min = 1, .max = 4096})
           .Key("lr", &C::lr, "Learning rate of the pretraining phase", {.min = 0})
           .Key("finetune_lr", &C::finetune_lr, "Learning rate of the fine-tuning phase",
                {.min = 0})
           .Key("freeze_visual_in_finetune", &C::freeze_visual_in_finetune,
                "Freeze the visual encoder when fine-tuning (actors then ship features)")
           .Key("checkpoint", &C::checkpoint,
                "Start from this checkpoint (e.g. another run's pretrained.ckpt) instead of "
                "pretraining ('' = pretrain)")
           .Key("eval_every", &C::eval_every,
                "Updates between evaluations of data.eval_splits while pretraining, to see "
                "where IL stops improving (0: none; the pretrained weights are evaluated anyway)",
                {.min = 0});
  return *section;
}

namespace {
// The names of the Blind values, the choices of data.eval_blind and
// data.train_blind.
std::vector<std::string> BlindChoices() {
  std::vector<std::string> names;
  names.reserve(kNumBlinds);
  for (int b = 0; b < kNumBlinds; ++b) names.push_back(BlindName(static_cast<Blind>(b)));
  return names;
}
}  // namespace

const config::Section<DataConfig>& DataConfigSection() {
  using C = DataConfig;
  static const auto* section =
      &(new config::Section<C>("data"))
           ->Key("dir", &C::dir, "Dataset root (<dir>/<split>/<split>.json.gz)")
           .Key("generate_preset", &C::generate_preset,
                "Preset `budvln train` generates into data.dir when it is missing ('' = never)")
           .Key("eval_splits", &C::eval_splits, "Splits evaluated at the end of a run")
           .Key("eval_max_episodes", &C::eval_max_episodes,
                "Evaluate at most this many episodes per split (0: all)", {.min = 0})
           .Key("eval_untrained", &C::eval_untrained,
                "Also evaluate the untrained policy before pretraining (a table row)")
           .Key("eval_blind", &C::eval_blind,
                "Evaluate without the instruction (every word unknown) or without vision (grey "
                "frames), to measure what the agent relies on (none, instruction, vision)",
                {.choices = BlindChoices()})
           .Key("train_blind", &C::train_blind,
                "Train (and evaluate) without the instruction or without vision: a unimodal "
                "baseline (none, instruction, vision)",
                {.choices = BlindChoices()});
  return *section;
}

namespace {
Blind BlindNamed(const std::string& name) {
  for (int b = 0; b < kNumBlinds; ++b) {
    if (name == BlindName(static_cast<Blind>(b))) return static_cast<Blind>(b);
  }
  return Blind::kNone;  // unreachable: the config's choices are checked on reading
}
}  // namespace

Blind TrainingSession::EvalBlind() const {
  const Blind eval = BlindNamed(data_.eval_blind);
  return eval != Blind::kNone ? eval : TrainBlind();
}

Blind TrainingSession::TrainBlind() const { return BlindNamed(data_.train_blind); }

InboxConfig TrainingSession::InboxFor(int max_policy_lag) const {
  InboxConfig c;
  c.max_policy_lag = max_policy_lag;
  c.max_steps = config_.GetInt("env.max_steps");
  c.frame_height = model_.image_height;
  c.frame_width = model_.image_width;
  c.frame_rgb = model_.uses_rgb();
  c.frame_depth = model_.uses_depth();
  c.feature_dim = model_.feature_dim;
  return c;
}

ObsKind TrainingSession::TrainObservations(bool freeze_visual) const {
  const bool features = freeze_visual || !model_.rgb_encoder_onnx.empty();
  return features ? ObsKind::kFeatures : ObsKind::kPixels;
}

}  // namespace budvln::learner
