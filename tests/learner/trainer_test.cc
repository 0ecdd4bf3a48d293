#include "learner/trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/rng.h"

namespace budvln::learner {
namespace {

constexpr int kFeat = 8;

model::ModelConfig TinyModel() {
  model::ModelConfig c;
  c.image_height = 16;
  c.image_width = 16;
  c.conv_channels = {4};
  c.feature_dim = kFeat;
  c.vocab_size = 20;
  c.max_instruction_tokens = 12;
  c.embed_dim = 6;
  c.instruction_hidden = 5;
  c.action_embed_dim = 3;
  c.state_hidden = 10;
  c.attention_dim = 6;
  c.head_hidden = 12;
  c.frozen_groups = {"visual"};  // features in, as in fine-tuning
  c.lr_schedule = "constant";
  c.warmup_steps = 0;
  c.grad_clip_norm = 0;
  c.weight_decay = 0;
  return c;
}

Trajectory RandomTrajectory(Rng* rng, int steps, float temperature) {
  Trajectory t;
  t.temperature = temperature;
  t.observations.kind = ObsKind::kFeatures;
  t.observations.dim = kFeat;
  for (int s = 0; s < steps; ++s) {
    Step st;
    st.action = static_cast<Action>(rng->UniformInt(kNumActions));
    for (auto& lp : st.logprobs) lp = static_cast<float>(std::log(0.25) + 0.1 * rng->Normal());
    t.steps.push_back(st);
    for (int k = 0; k < kFeat; ++k) {
      t.observations.features.push_back(static_cast<float>(rng->Uniform()));
    }
  }
  return t;
}

struct Fixture {
  LearnerConfig cfg;
  std::map<int64_t, std::vector<int32_t>> instr;
  model::Threads threads{1};
  Rng rng{11};

  Fixture() {
    cfg.kl_beta = 0.1;
    for (int64_t e = 0; e < 4; ++e) instr[e] = {3, 4, 5 + static_cast<int>(e), 6, 0, 0};
  }
  TokenLookup Tokens() {
    return [this](const std::string&, int64_t id) -> const std::vector<int32_t>& {
      return instr.at(id);
    };
  }
  std::unique_ptr<Trainer> Make(const model::ModelConfig& model = TinyModel()) {
    auto policy = std::make_unique<model::Policy>(model);
    auto ref = std::make_unique<model::Policy>(model);
    // A reference that differs from the policy, so the KL term is non-zero.
    for (auto& v : ref->params().values()) v *= 0.9f;
    return std::make_unique<Trainer>(cfg, model::AdamWOptionsFrom(model, 1e-2, 1),
                                     std::move(policy), std::move(ref), &threads);
  }
  Rollout Group(int64_t episode, std::vector<double> spl) {
    Rollout r;
    r.split = "train";
    r.episode_id = episode;
    r.kind = RolloutKind::kGroup;
    for (double s : spl) {
      Trajectory t = RandomTrajectory(&rng, 3 + static_cast<int>(rng.UniformInt(4)), 0.4f);
      t.metrics.success = s > 0 ? 1 : 0;
      t.metrics.spl = s;
      t.metrics.distance_to_goal = s > 0 ? 1.0 : 5.0;
      r.trajectories.push_back(t);
    }
    return r;
  }
  Rollout Rect(int64_t episode, int steps, int prefix) {
    Rollout r;
    r.split = "train";
    r.episode_id = episode;
    r.kind = RolloutKind::kRectification;
    r.prefix_length = prefix;
    r.trajectories.push_back(RandomTrajectory(&rng, steps, 1.f));
    for (int t = prefix; t < steps; ++t) {
      auto& st = r.trajectories[0].steps[static_cast<size_t>(t)];
      st.label = static_cast<uint8_t>(st.action);
    }
    return r;
  }
};

TEST(TrainerTest, GradientMatchesFiniteDifferencesOfTheUpdateLoss) {
  Fixture f;
  f.cfg.max_batch_trajectories = 3;  // several chunks, uneven lengths
  auto trainer = f.Make();
  std::vector<Rollout> rollouts = {f.Group(0, {0.9, 0.0, 0.5, 0.7}), f.Rect(1, 7, 3),
                                   f.Group(2, {0.0, 0.8, 0.0, 0.0})};
  std::vector<float> grads;
  const UpdateStats s = trainer->ComputeGradients(rollouts, f.Tokens(), &grads);
  EXPECT_EQ(s.instructions, 3);
  EXPECT_EQ(s.groups, 2);
  EXPECT_EQ(s.rectifications, 1);
  EXPECT_GT(s.kl, 0);
  EXPECT_NE(s.loss_grpo, 0);
  EXPECT_NE(s.loss_rect, 0);

  auto& params = trainer->policy().params();
  const int64_t n = params.num_trainable();
  Rng pick(3);
  std::vector<float> scratch;
  int nonzero = 0;  // checks where the gradient is not trivially zero
  for (int k = 0; k < 30; ++k) {
    const size_t i = static_cast<size_t>(pick.UniformInt(static_cast<uint64_t>(n)));
    const float orig = params.values()[i];
    const float h = 1e-2f;
    params.values()[i] = orig + h;
    const double lp = trainer->ComputeGradients(rollouts, f.Tokens(), &scratch).loss;
    params.values()[i] = orig - h;
    const double lm = trainer->ComputeGradients(rollouts, f.Tokens(), &scratch).loss;
    params.values()[i] = orig;
    const double numeric = (lp - lm) / (2.0 * h);
    EXPECT_NEAR(grads[i], numeric, 2e-3 + 2e-2 * std::abs(numeric)) << "parameter " << i;
    nonzero += std::abs(numeric) > 1e-3 ? 1 : 0;
  }
  // The check covered parameters the loss depends on, not only dead ones.
  EXPECT_GE(nonzero, 10);
}

// learner.ratio_temperature reaches the ratio: the sampling temperature
// spelled out equals the default (0), another one changes the ratio.
TEST(TrainerTest, TheRatioTemperatureIsTheKeys) {
  std::vector<double> ratios;
  for (double tau : {0.0, 0.4, 1.0}) {
    Fixture f;
    f.cfg.ratio_temperature = tau;
    auto trainer = f.Make();
    std::vector<Rollout> rollouts = {f.Group(0, {0.9, 0.0, 0.5, 0.7})};
    std::vector<float> grads;
    ratios.push_back(trainer->ComputeGradients(rollouts, f.Tokens(), &grads).mean_ratio);
  }
  EXPECT_EQ(ratios[0], ratios[1]);
  EXPECT_GT(std::abs(ratios[2] - ratios[0]), 1e-3);
}

TEST(TrainerTest, DegenerateGroupsAreSkippedAndCounted) {
  Fixture f;
  auto trainer = f.Make();
  std::vector<Rollout> rollouts = {f.Group(0, {0.5, 0.5, 0.5, 0.5})};
  const UpdateStats s = trainer->Update(rollouts, f.Tokens());
  EXPECT_EQ(s.degenerate_groups, 1);
  EXPECT_EQ(s.instructions, 0);
  EXPECT_FALSE(s.applied);
}

TEST(TrainerTest, RectificationAloneHasNoGrpoLoss) {
  Fixture f;
  auto trainer = f.Make();
  std::vector<Rollout> rollouts = {f.Rect(0, 6, 2)};
  std::vector<float> grads;
  const UpdateStats s = trainer->ComputeGradients(rollouts, f.Tokens(), &grads);
  EXPECT_EQ(s.loss_grpo, 0);
  EXPECT_GT(s.loss_rect, 0);
  EXPECT_EQ(s.kl, 0);
}

TEST(TrainerTest, RepeatedRectificationUpdatesLowerTheLoss) {
  Fixture f;
  auto trainer = f.Make();
  std::vector<Rollout> rollouts = {f.Rect(0, 8, 2), f.Rect(1, 6, 0)};
  const double first = trainer->Update(rollouts, f.Tokens()).loss;
  UpdateStats last;
  for (int i = 0; i < 200; ++i) last = trainer->Update(rollouts, f.Tokens());
  EXPECT_TRUE(last.applied);
  EXPECT_LT(last.loss, 0.5 * first);
}

TEST(TrainerTest, ExplodingGradientKeepsTheWeights) {
  Fixture f;
  f.cfg.explode_grad_norm = 1e-9;
  auto trainer = f.Make();
  const std::vector<float> before(trainer->policy().params().values().begin(),
                                  trainer->policy().params().values().end());
  std::vector<Rollout> rollouts = {f.Rect(0, 6, 1)};
  const UpdateStats s = trainer->Update(rollouts, f.Tokens());
  EXPECT_FALSE(s.applied);
  EXPECT_NE(s.rejected_reason.find("explode_grad_norm"), std::string::npos);
  const auto after = trainer->policy().params().values();
  EXPECT_TRUE(std::equal(before.begin(), before.end(), after.begin()));
}

// Fine-tuning the LoRA adapters alone (model.lora_rank > 0, every base group
// in model.frozen_groups): the adapters learn, nothing else moves by a bit.
TEST(TrainerTest, LoraOnlyFineTuningTrainsTheAdaptersAlone) {
  Fixture f;
  model::ModelConfig c = TinyModel();
  c.lora_rank = 2;
  c.lora_targets = {"state_gru.ih", "attn.q", "head.fc1", "head.fc2"};
  c.frozen_groups = {"visual", "instruction", "state", "head"};
  c.weight_decay = 0.1;  // decoupled decay must not reach frozen tensors either
  auto trainer = f.Make(c);
  const auto& params = trainer->policy().params();
  std::vector<std::vector<float>> before;
  for (size_t i = 0; i < params.tensors().size(); ++i) {
    const float* d = params.data(static_cast<int>(i));
    before.emplace_back(d, d + params.tensors()[i].size);
  }
  std::vector<Rollout> rollouts = {f.Rect(0, 8, 2), f.Rect(1, 6, 0), f.Group(2, {0.9, 0.0, 0.5})};
  const double first = trainer->Update(rollouts, f.Tokens()).loss;
  UpdateStats last;
  for (int i = 0; i < 100; ++i) last = trainer->Update(rollouts, f.Tokens());
  ASSERT_TRUE(last.applied);
  EXPECT_LT(last.loss, first) << "the adapters alone must still lower the loss";
  int lora = 0, lora_moved = 0;
  for (size_t i = 0; i < params.tensors().size(); ++i) {
    const model::TensorSpec& t = params.tensors()[i];
    const float* d = params.data(static_cast<int>(i));
    const bool same = std::equal(before[i].begin(), before[i].end(), d);
    if (t.group == model::Group::kLora) {
      ++lora;
      lora_moved += !same;
    } else {
      EXPECT_TRUE(same) << t.name << " (frozen) changed";
    }
  }
  EXPECT_EQ(lora, 8);  // A and B of four maps
  EXPECT_EQ(lora_moved, lora) << "every adapter matrix should have learned";
}

}  // namespace
}  // namespace budvln::learner
