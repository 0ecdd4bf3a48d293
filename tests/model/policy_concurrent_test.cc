// Thread-count determinism: 1 and 2 threads give bitwise-equal logits,
// gradients, optimizer updates and inference outputs (one thread and N threads must agree bitwise).
#include <gtest/gtest.h>

#include "model/adamw.h"
#include "model/policy.h"
#include "model_testing.h"

// Debian's libtbb is not built with ThreadSanitizer, so TSan cannot see the
// synchronisation inside the TBB scheduler: model::Threads annotates the
// hand-offs of our tasks, and races reported inside TBB's own inlined
// scheduler code (tbb::detail::d1, e.g. range splitting) are suppressed.
#if defined(__SANITIZE_THREAD__)
extern "C" const char* __tsan_default_suppressions() {
  return "race:tbb::detail::d1::\nrace:/oneapi/tbb/\n";
}
#endif

namespace budvln::model {
namespace {

struct Outputs {
  std::vector<float> logits, grads, updated, infer;
};

Outputs RunWith(int threads, const ModelConfig& c, const testing::OwnedBatch<float>& batch) {
  const Threads th(threads);
  Policy policy(c);
  Outputs run;
  const int Tn = batch.view.T_len, B = batch.view.B;
  run.logits.resize(size_t(Tn) * B * kNumActions);
  Policy::Cache cache;
  Workspace<float> ws;
  policy.Forward(th, batch.view, &cache, run.logits.data());
  std::vector<float> dl(run.logits.size());
  for (size_t i = 0; i < dl.size(); ++i) dl[i] = 0.01f * float(i % 7) - 0.03f;
  run.grads.assign(policy.params().size(), 0.f);
  policy.Backward(th, &ws, batch.view, cache, dl.data(), run.grads);
  AdamW opt(AdamWOptionsFrom(c, 3e-4, 10000), policy.params());
  opt.Step(th, &policy.params(), run.grads);
  run.updated.assign(policy.params().values().begin(), policy.params().values().end());
  auto state = policy.NewState(B);
  for (int b = 0; b < B; ++b) {
    policy.ResetEnv(th, &state, b, std::span<const int32_t>(batch.tokens.data() + b * 10, 10));
  }
  run.infer.resize(B * kNumActions);
  policy.Step(th, &state, {batch.pixels.data(), nullptr}, run.infer.data());
  return run;
}

TEST(ConcurrentTest, OneAndTwoThreadsGiveBitwiseEqualResults) {
  ModelConfig c;  // the default architecture at 64x64
  c.lora_rank = 4;
  const auto batch = testing::RandomBatch<float>(c, 6, {6, 4, 6, 1, 5, 6, 2, 6, 3}, 77);
  const Outputs one = RunWith(1, c, batch);
  const Outputs two = RunWith(2, c, batch);
  EXPECT_EQ(one.logits, two.logits);
  EXPECT_EQ(one.grads, two.grads);
  EXPECT_EQ(one.updated, two.updated);
  EXPECT_EQ(one.infer, two.infer);
  double norm = 0;
  for (float g : one.grads) norm += std::abs(g);
  EXPECT_GT(norm, 0.0);
}

}  // namespace
}  // namespace budvln::model
