// The whole policy: gradient checks over padded batches (double precision),
// inference == training (RGB, depth, RGB-D), frame inputs, frozen-encoder
// features, LoRA, errors.
#include "model/policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "model/distributions.h"
#include "model_testing.h"

namespace budvln::model {
namespace {

using testing::ExpectGradient;
using testing::RandomBatch;
using testing::TinyConfig;

// Checks d loss / d params of loss = sum_valid <logits, R> for every tensor.
void CheckPolicyGradients(const ModelConfig& config, int T_len, std::vector<int32_t> lengths,
                          bool features, int checks_per_tensor) {
  PolicyT<double> policy(config);
  auto batch = RandomBatch<double>(config, T_len, lengths, 11, features);
  const int B = static_cast<int>(lengths.size());
  Rng rng(12);
  std::vector<double> R(size_t(T_len) * B * kNumActions);
  for (auto& v : R) v = rng.Uniform(-1, 1);
  typename PolicyT<double>::Cache cache;
  Workspace<double> ws;
  std::vector<double> logits(R.size());
  auto loss = [&] {
    policy.Forward(SerialThreads(), batch.view, &cache, logits.data());
    double s = 0;
    for (int t = 0; t < T_len; ++t)
      for (int b = 0; b < B; ++b)
        if (t < lengths[b])
          for (int a = 0; a < kNumActions; ++a) {
            const size_t i = (size_t(t) * B + b) * kNumActions + a;
            s += logits[i] * R[i];
          }
    return s;
  };
  loss();
  std::vector<double> grads(policy.params().size(), 0.0);
  // Padded rows get garbage upstream gradients: Backward must ignore them.
  std::vector<double> dl = R;
  for (int t = 0; t < T_len; ++t)
    for (int b = 0; b < B; ++b)
      if (t >= lengths[b])
        for (int a = 0; a < kNumActions; ++a) dl[(size_t(t) * B + b) * kNumActions + a] = 1e3;
  policy.Backward(SerialThreads(), &ws, batch.view, cache, dl.data(), grads);
  int checked = 0;
  for (size_t id = 0; id < policy.params().tensors().size(); ++id) {
    const TensorSpec& t = policy.params().tensors()[id];
    if (features && t.group == Group::kVisual) continue;
    double* g = policy.params().grad(grads, static_cast<int>(id));
    ASSERT_NE(g, nullptr);
    ExpectGradient(t.name.c_str(), policy.params().data(static_cast<int>(id)), t.size, g, loss,
                   checks_per_tensor, 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(PolicyGradientTest, PixelsPaddedBatchMatchesFiniteDifferences) {
  CheckPolicyGradients(TinyConfig(), 5, {5, 3, 1}, /*features=*/false, 6);
}

// Depth alone (one input channel) and RGB-D (four): the first convolution's
// weights see each channel, so a wrong channel stride shows up here.
TEST(PolicyGradientTest, DepthAndRgbdInputsMatchFiniteDifferences) {
  for (const char* inputs : {"depth", "rgbd"}) {
    SCOPED_TRACE(inputs);
    ModelConfig c = TinyConfig();
    c.inputs = inputs;
    CheckPolicyGradients(c, 4, {4, 2}, /*features=*/false, 6);
  }
}

TEST(PolicyGradientTest, FeaturesOver55StepsMatchesFiniteDifferences) {
  CheckPolicyGradients(TinyConfig(), 55, {55, 40}, /*features=*/true, 4);
}

TEST(PolicyGradientTest, LoraAdaptersMatchFiniteDifferences) {
  ModelConfig c = TinyConfig();
  c.lora_rank = 2;
  c.lora_targets = {"visual.fc", "instr_gru.fwd.hh", "state_gru.hh", "attn.k", "head.fc1"};
  // Non-zero B so the adapters are active, then check every tensor: an A and
  // a B per target.
  PolicyT<double> policy(c);
  Rng rng(5);
  int adapters = 0;
  for (size_t id = 0; id < policy.params().tensors().size(); ++id) {
    const TensorSpec& t = policy.params().tensors()[id];
    if (t.group != Group::kLora) continue;
    ++adapters;
    for (int64_t j = 0; j < t.size; ++j) policy.params().data(int(id))[j] = rng.Uniform(-0.5, 0.5);
  }
  ASSERT_EQ(adapters, 2 * static_cast<int>(c.lora_targets.size()));
  for (const std::string& target : c.lora_targets) {
    EXPECT_GE(policy.params().Find(target + ".lora_a"), 0) << target;
    EXPECT_GE(policy.params().Find(target + ".lora_b"), 0) << target;
  }
  auto batch = RandomBatch<double>(c, 4, {4, 2}, 3);
  typename PolicyT<double>::Cache cache;
  Workspace<double> ws;
  std::vector<double> logits(4 * 2 * kNumActions), R(logits.size());
  for (auto& v : R) v = rng.Uniform(-1, 1);
  auto loss = [&] {
    policy.Forward(SerialThreads(), batch.view, &cache, logits.data());
    double s = 0;
    for (int t = 0; t < 4; ++t)
      for (int b = 0; b < 2; ++b)
        if (t < batch.lengths[b])
          for (int a = 0; a < 4; ++a) s += logits[(t * 2 + b) * 4 + a] * R[(t * 2 + b) * 4 + a];
    return s;
  };
  loss();
  std::vector<double> grads(policy.params().size(), 0.0);
  policy.Backward(SerialThreads(), &ws, batch.view, cache, R.data(), grads);
  for (size_t id = 0; id < policy.params().tensors().size(); ++id) {
    const TensorSpec& t = policy.params().tensors()[id];
    if (t.group != Group::kLora) continue;
    ExpectGradient(t.name.c_str(), policy.params().data(int(id)), t.size,
                   policy.params().grad(grads, int(id)), loss, 8, 1e-5);
  }
}

// Runs B envs step by step and returns their logits [T, B, 4].
std::vector<float> RunInference(const Policy& policy, const testing::OwnedBatch<float>& batch,
                                const Threads& th) {
  const int Tn = batch.view.T_len, B = batch.view.B;
  auto state = policy.NewState(B);
  for (int b = 0; b < B; ++b) {
    policy.ResetEnv(th, &state, b,
                    std::span<const int32_t>(batch.tokens.data() + b * batch.view.token_stride,
                                             batch.view.token_stride));
  }
  std::vector<float> logits(size_t(Tn) * B * kNumActions);
  const int64_t frame = policy.frame_size();
  for (int t = 0; t < Tn; ++t) {
    StepObs<float> obs;
    if (!batch.pixels.empty()) obs.pixels = batch.pixels.data() + int64_t{t} * B * frame;
    if (!batch.features.empty()) {
      obs.features = batch.features.data() + int64_t{t} * B * policy.feature_dim();
    }
    policy.Step(th, &state, obs, logits.data() + size_t(t) * B * kNumActions);
    policy.RecordActions(&state, std::span<const int32_t>(batch.actions.data() + size_t(t) * B, B));
  }
  return logits;
}

TEST(PolicyModesTest, StepByStepInferenceEqualsWholeSequenceForwardBitwise) {
  for (const char* inputs : {"rgb", "depth", "rgbd"}) {
    SCOPED_TRACE(inputs);
    ModelConfig c;  // the default architecture, smaller frames
    c.inputs = inputs;
    c.image_height = 32;
    c.image_width = 32;
    Policy policy(c);
    EXPECT_EQ(policy.frame_size(), int64_t{c.input_channels()} * 32 * 32);
    for (bool features : {false, true}) {
      auto batch = RandomBatch<float>(c, 9, {9, 9, 9, 9, 9}, 21, features);
      Policy::Cache cache;
      std::vector<float> train(size_t(9) * 5 * kNumActions);
      policy.Forward(SerialThreads(), batch.view, &cache, train.data());
      const std::vector<float> infer = RunInference(policy, batch, SerialThreads());
      ASSERT_EQ(train.size(), infer.size());
      for (size_t i = 0; i < train.size(); ++i) ASSERT_EQ(train[i], infer[i]) << i;
    }
  }
}

// The CNN's input from a frame: RGB / 255 in channels 0-2, then depth as
// DepthToWire stores it / 65535; depth clipped to [0, max] and rounded.
TEST(PolicyInputsTest, FramesBecomeChannelsInOrderAndDepthIsNormalised) {
  const std::vector<float> metres = {-1.f, 0.f, 2.5f, 10.f, 12.f, std::nanf("")};
  std::vector<uint16_t> wire(metres.size());
  DepthToWire(metres, 10.0, wire.data());
  EXPECT_EQ(wire, (std::vector<uint16_t>{0, 0, 16384, 65535, 65535, 0}));
  const std::vector<uint8_t> rgb = {0, 51, 255, 102, 204, 153};  // 2 pixels, HWC
  const std::vector<uint16_t> depth = {65535, 13107};
  std::vector<float> rgbd(8), d(2), only_rgb(6);
  FrameToInput(rgb.data(), depth.data(), 1, 2, rgbd.data());
  FrameToInput(nullptr, depth.data(), 1, 2, d.data());
  FrameToInput(rgb.data(), nullptr, 1, 2, only_rgb.data());
  const std::vector<float> want = {0.f, 0.4f, 0.2f, 0.8f, 1.f, 0.6f, 1.f, 0.2f};  // CHW
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(rgbd[i], want[i], 1e-6) << i;
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(only_rgb[i], rgbd[i]) << i;
  EXPECT_EQ(d[0], rgbd[6]);
  EXPECT_EQ(d[1], rgbd[7]);
  // The channels are part of the architecture: checkpoints of one are not
  // weights of another.
  ModelConfig c = TinyConfig();
  const uint64_t rgb_hash = Policy(c).params().ArchHash();
  c.inputs = "depth";
  const uint64_t depth_hash = Policy(c).params().ArchHash();
  c.inputs = "rgbd";
  const uint64_t rgbd_hash = Policy(c).params().ArchHash();
  EXPECT_NE(rgb_hash, depth_hash);
  EXPECT_NE(rgb_hash, rgbd_hash);
  EXPECT_NE(depth_hash, rgbd_hash);
}

TEST(PolicyModesTest, IndependentResetsMatchFreshTrajectories) {
  ModelConfig c = TinyConfig();
  Policy policy(c);
  const int B = 3, Tn = 6;
  auto a = RandomBatch<float>(c, Tn, {Tn, Tn, Tn}, 31);
  auto fresh = RandomBatch<float>(c, Tn, {Tn, Tn, Tn}, 32);
  // Env 1 runs a's trajectory for 2 steps, then resets to fresh's trajectory 1.
  auto state = policy.NewState(B);
  auto tokens = [](const testing::OwnedBatch<float>& o, int b) {
    return std::span<const int32_t>(o.tokens.data() + b * o.view.token_stride, o.view.token_stride);
  };
  for (int b = 0; b < B; ++b) policy.ResetEnv(SerialThreads(), &state, b, tokens(a, b));
  const int64_t frame = policy.frame_size();
  std::vector<float> logits(B * kNumActions), frames(B * frame);
  std::vector<int32_t> actions(B);
  for (int s = 0; s < 2 + Tn; ++s) {
    for (int b = 0; b < B; ++b) {
      const bool switched = b == 1 && s >= 2;
      const auto& src = switched ? fresh : a;
      const int t = switched ? s - 2 : std::min(s, Tn - 1);
      std::copy_n(src.pixels.data() + (int64_t{t} * B + b) * frame, frame,
                  frames.data() + b * frame);
      actions[b] = src.actions[t * B + b];
    }
    policy.Step(SerialThreads(), &state, {frames.data(), nullptr}, logits.data());
    policy.RecordActions(&state, actions);
    if (s == 1) policy.ResetEnv(SerialThreads(), &state, 1, tokens(fresh, 1));
    if (s >= 2) {
      // Row 1 of a training batch of B rows = fresh's trajectory 1.
      std::vector<float> train(size_t(Tn) * B * kNumActions);
      Policy::Cache cache;
      policy.Forward(SerialThreads(), fresh.view, &cache, train.data());
      for (int j = 0; j < kNumActions; ++j) {
        ASSERT_EQ(logits[kNumActions + j], train[((s - 2) * B + 1) * kNumActions + j]) << s;
      }
    }
  }
}

TEST(PolicyModesTest, FrozenEncoderFeaturesGiveThePixelResults) {
  ModelConfig c = TinyConfig();
  c.frozen_groups = {"visual"};
  Policy policy(c);
  auto batch = RandomBatch<float>(c, 4, {4, 4}, 41);
  const int B = 2;
  // Actor side: per step, features of the B frames, then a features Step.
  auto ps = policy.NewState(B), fs = policy.NewState(B);
  for (int b = 0; b < B; ++b) {
    std::span<const int32_t> tok(batch.tokens.data() + b * 10, 10);
    policy.ResetEnv(SerialThreads(), &ps, b, tok);
    policy.ResetEnv(SerialThreads(), &fs, b, tok);
  }
  std::vector<float> features(size_t(4) * B * c.feature_dim);
  Workspace<float> ws;
  for (int t = 0; t < 4; ++t) {
    const float* px = batch.pixels.data() + int64_t{t} * B * policy.frame_size();
    float* ft = features.data() + size_t(t) * B * c.feature_dim;
    policy.EncodeFrames(SerialThreads(), &ws, B, px, ft);
    std::vector<float> lp(B * 4), lf(B * 4);
    policy.Step(SerialThreads(), &ps, {px, nullptr}, lp.data());
    policy.Step(SerialThreads(), &fs, {nullptr, ft}, lf.data());
    EXPECT_EQ(lp, lf);
    std::span<const int32_t> act(batch.actions.data() + t * B, B);
    policy.RecordActions(&ps, act);
    policy.RecordActions(&fs, act);
  }
  // Learner side: training on the shipped features gives the pixel gradients
  // of every trainable tensor.
  auto fb = batch;
  fb.view.obs = {nullptr, features.data()};
  std::vector<float> l1(4 * B * 4), l2(l1.size()), dl(l1.size(), 0.25f);
  Policy::Cache c1, c2;
  policy.Forward(SerialThreads(), batch.view, &c1, l1.data());
  policy.Forward(SerialThreads(), fb.view, &c2, l2.data());
  EXPECT_EQ(l1, l2);
  std::vector<float> g1(policy.params().size(), 0.f), g2(g1.size(), 0.f);
  policy.Backward(SerialThreads(), &ws, batch.view, c1, dl.data(), g1);
  policy.Backward(SerialThreads(), &ws, fb.view, c2, dl.data(), g2);
  EXPECT_EQ(g1, g2);
  EXPECT_GT(policy.params().num_trainable(), 0);
  EXPECT_LT(policy.params().num_trainable(), policy.params().size());
}

TEST(PolicyLoraTest, ZeroInitialisedAdaptersEqualTheBaseModel) {
  ModelConfig base = TinyConfig();
  ModelConfig lora = base;
  lora.lora_rank = 3;
  lora.lora_alpha = 6;
  lora.lora_targets = {"visual.fc", "instr_gru.bwd.ih", "state_gru.ih", "state_gru.hh",
                       "attn.q",    "head.fc1",         "head.fc2"};
  Policy p0(base), p1(lora);
  EXPECT_GT(p1.params().size(), p0.params().size());
  EXPECT_NE(p0.params().ArchHash(), p1.params().ArchHash());
  auto batch = RandomBatch<float>(base, 5, {5, 2, 4}, 51);
  std::vector<float> l0(5 * 3 * 4), l1(l0.size());
  Policy::Cache c0, c1;
  Workspace<float> ws;
  p0.Forward(SerialThreads(), batch.view, &c0, l0.data());
  p1.Forward(SerialThreads(), batch.view, &c1, l1.data());
  EXPECT_EQ(l0, l1);
  // The adapters do receive gradients (B's gradient is non-zero at B = 0).
  std::vector<float> g(p1.params().size(), 0.f), dl(l1.size(), 1.f);
  p1.Backward(SerialThreads(), &ws, batch.view, c1, dl.data(), g);
  const int b_id = p1.params().Find("head.fc1.lora_b");
  ASSERT_GE(b_id, 0);
  double norm = 0;
  for (int64_t j = 0; j < p1.params().tensors()[b_id].size; ++j) {
    norm += std::abs(p1.params().grad(g, b_id)[j]);
  }
  EXPECT_GT(norm, 0.0);
}

TEST(PolicyErrorsTest, BadConfigAndBadTokensAreErrors) {
  ModelConfig c = TinyConfig();
  c.lora_rank = 2;
  c.lora_targets = {"head.fc9"};
  EXPECT_THROW(Policy{c}, Error);
  c = TinyConfig();
  c.frozen_groups = {"vision"};
  EXPECT_THROW(Policy{c}, Error);
  c = TinyConfig();
  c.conv_channels = {};
  EXPECT_THROW(Policy{c}, Error);
  c = TinyConfig();  // an ONNX encoder sees RGB: depth needs the CNN
  c.rgb_encoder_onnx = "resnet.onnx";
  c.encoder_hash = 5;
  c.inputs = "rgbd";
  try {
    Policy p(c);
    ADD_FAILURE() << "an ONNX encoder with depth inputs was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("model.inputs"), std::string::npos) << e.what();
  }
  Policy policy(TinyConfig());
  auto state = policy.NewState(1);
  const std::vector<int32_t> bad = {3, 4, 999, 0};
  EXPECT_THROW(policy.ResetEnv(SerialThreads(), &state, 0, bad), Error);
  const std::vector<int32_t> too_long(40, 5);
  EXPECT_THROW(policy.ResetEnv(SerialThreads(), &state, 0, too_long), Error);
  auto batch = RandomBatch<float>(TinyConfig(), 3, {3}, 61);
  batch.actions[0] = 7;
  std::vector<float> logits(3 * 4);
  Policy::Cache cache;
  EXPECT_THROW(policy.Forward(SerialThreads(), batch.view, &cache, logits.data()), Error);
}

TEST(PolicyTest, CopyIsAnIndependentFrozenReference) {
  Policy policy(TinyConfig());
  const Policy reference = policy;
  auto batch = RandomBatch<float>(TinyConfig(), 3, {3, 2}, 71);
  std::vector<float> a(3 * 2 * 4), b(a.size());
  Policy::Cache cache;
  reference.Forward(SerialThreads(), batch.view, &cache, a.data());
  policy.params().values()[0] += 1.0f;
  policy.Forward(SerialThreads(), batch.view, &cache, b.data());
  std::vector<float> c(a.size());
  reference.Forward(SerialThreads(), batch.view, &cache, c.data());
  EXPECT_EQ(a, c);
  EXPECT_NE(a, b);
  // KL between the policy and its reference is 0 for an exact copy.
  EXPECT_EQ(KlDivergence<float>(4, a.data(), c.data()), 0.0f);
}

}  // namespace
}  // namespace budvln::model
