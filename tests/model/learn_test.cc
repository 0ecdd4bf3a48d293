// A tiny supervised task learned end to end through the public API: the
// frame shows a bright square in one of four quadrants and the label is the
// quadrant ("follow the arrow"). Cross-entropy gradients are computed here,
// as the learner does, and fed to Backward as dloss/dlogits.
#include <gtest/gtest.h>

#include "model/adamw.h"
#include "model/distributions.h"
#include "model/layers.h"
#include "model/policy.h"

namespace budvln::model {
namespace {

ModelConfig TaskConfig() {
  ModelConfig c;
  c.image_height = 16;
  c.image_width = 16;
  c.conv_channels = {8, 16};
  c.feature_dim = 32;
  c.vocab_size = 20;
  c.max_instruction_tokens = 8;
  c.embed_dim = 8;
  c.instruction_hidden = 8;
  c.action_embed_dim = 4;
  c.state_hidden = 32;
  c.attention_dim = 16;
  c.head_hidden = 32;
  return c;
}

// A frame [3, 16, 16] of noise with a bright 6x6 square in quadrant `label`.
void DrawFrame(Rng* rng, int label, float* chw) {
  for (int i = 0; i < 3 * 256; ++i) chw[i] = static_cast<float>(rng->Uniform(0.0, 0.3));
  const int y0 = (label / 2) * 8 + 1, x0 = (label % 2) * 8 + 1;
  for (int c = 0; c < 3; ++c)
    for (int y = y0; y < y0 + 6; ++y)
      for (int x = x0; x < x0 + 6; ++x) chw[(c * 16 + y) * 16 + x] = 1.0f;
}

TEST(LearnTest, FollowTheArrowReachesOver95PercentIn150Steps) {
  const ModelConfig c = TaskConfig();
  Policy policy(c);
  AdamWOptions o;
  o.lr = 3e-3;
  o.weight_decay = 0.0;
  AdamW opt(o, policy.params());
  const int T = 4, B = 16, frame = 3 * 256;
  Rng rng(2024);
  std::vector<float> pixels(size_t(T) * B * frame), logits(size_t(T) * B * 4), dl(logits.size());
  std::vector<int32_t> labels(T * B), lengths(B, T), tokens(B * 4, 0);
  for (int b = 0; b < B; ++b) tokens[b * 4] = 1 + b % 5;
  TrajectoryBatch<float> batch{
      T, B, lengths.data(), {pixels.data(), nullptr}, labels.data(), tokens.data(), 4};
  Policy::Cache cache;
  Workspace<float> ws;
  std::vector<float> grads(policy.params().size());
  for (int step = 0; step < 150; ++step) {
    for (int r = 0; r < T * B; ++r) {
      labels[r] = static_cast<int32_t>(rng.UniformInt(4));
      DrawFrame(&rng, labels[r], pixels.data() + size_t(r) * frame);
    }
    policy.Forward(SerialThreads(), batch, &cache, logits.data());
    // Mean cross-entropy: dl = (softmax(logits) - onehot) / (T * B).
    for (int r = 0; r < T * B; ++r) {
      Softmax<float>(4, logits.data() + r * 4, 1.0f, dl.data() + r * 4);
      dl[r * 4 + labels[r]] -= 1.0f;
      for (int a = 0; a < 4; ++a) dl[r * 4 + a] /= T * B;
    }
    std::fill(grads.begin(), grads.end(), 0.f);
    policy.Backward(SerialThreads(), &ws, batch, cache, dl.data(), grads);
    ASSERT_TRUE(opt.Step(SerialThreads(), &policy.params(), grads).applied);
  }
  // Evaluate with batched greedy inference on fresh frames.
  const int envs = 8, steps = 25;
  auto state = policy.NewState(envs);
  for (int e = 0; e < envs; ++e) {
    const int32_t tok[1] = {1 + e % 5};
    policy.ResetEnv(SerialThreads(), &state, e, tok);
  }
  int correct = 0, total = 0;
  std::vector<float> frames(size_t(envs) * frame), out(envs * 4);
  std::vector<int32_t> truth(envs), acts(envs);
  for (int s = 0; s < steps; ++s) {
    for (int e = 0; e < envs; ++e) {
      truth[e] = static_cast<int32_t>(rng.UniformInt(4));
      DrawFrame(&rng, truth[e], frames.data() + size_t(e) * frame);
    }
    policy.Step(SerialThreads(), &state, {frames.data(), nullptr}, out.data());
    for (int e = 0; e < envs; ++e) {
      acts[e] = SampleCategorical(4, out.data() + e * 4, 0.0f, nullptr);
      correct += acts[e] == truth[e];
      ++total;
    }
    // As in training, the label was also the action executed.
    policy.RecordActions(&state, truth);
  }
  const double accuracy = double(correct) / total;
  EXPECT_GT(accuracy, 0.95) << "accuracy " << accuracy;
  std::printf("follow-the-arrow: accuracy %.3f after 150 steps\n", accuracy);
}

}  // namespace
}  // namespace budvln::model
