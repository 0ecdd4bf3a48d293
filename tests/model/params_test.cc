// The parameter slab, checkpoints and AdamW.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "model/adamw.h"
#include "model/checkpoint.h"
#include "model/policy.h"
#include "model_testing.h"
#include "testing.h"

namespace budvln::model {
namespace {

using testing::RandomBatch;
using testing::TinyConfig;

TEST(ParamStoreTest, TrainableGroupsFormAPrefixAndValuesSurviveRelayout) {
  Policy policy(TinyConfig());
  ParamStore<float>& p = policy.params();
  EXPECT_EQ(p.num_trainable(), p.size());
  const std::vector<float> before(p.values().begin(), p.values().end());
  const int conv = p.Find("visual.conv0.w"), fc2 = p.Find("head.fc2.w");
  const float conv0 = p.data(conv)[3], fc20 = p.data(fc2)[1];
  const uint64_t arch = p.ArchHash(), layout = p.LayoutHash();
  p.SetTrainable(Group::kVisual, false);
  EXPECT_EQ(p.ArchHash(), arch);
  EXPECT_NE(p.LayoutHash(), layout);
  EXPECT_EQ(p.data(conv)[3], conv0);
  EXPECT_EQ(p.data(fc2)[1], fc20);
  int64_t visual = 0;
  for (const TensorSpec& t : p.tensors()) {
    if (t.group == Group::kVisual) {
      visual += t.size;
      EXPECT_GE(t.offset, p.num_trainable()) << t.name;
    } else {
      EXPECT_LT(t.offset, p.num_trainable()) << t.name;
    }
  }
  EXPECT_EQ(p.num_trainable(), p.size() - visual);
  EXPECT_EQ(p.grad(p.values(), conv), nullptr);
  // Every tensor's values survived the relayout, not only the two above.
  {
    Policy fresh(TinyConfig());
    const ParamStore<float>& q = fresh.params();
    ASSERT_EQ(std::vector<float>(q.values().begin(), q.values().end()), before);
    for (size_t id = 0; id < p.tensors().size(); ++id) {
      const TensorSpec& t = p.tensors()[id];
      EXPECT_EQ(std::vector<float>(p.data(int(id)), p.data(int(id)) + t.size),
                std::vector<float>(q.data(int(id)), q.data(int(id)) + t.size))
          << t.name;
    }
  }
  // Broadcasting: copying values() into another instance gives the same model.
  Policy other(TinyConfig());
  other.params().SetTrainable(Group::kVisual, false);
  ASSERT_EQ(other.params().LayoutHash(), p.LayoutHash());
  std::copy(p.values().begin(), p.values().end(), other.params().values().begin());
  auto batch = RandomBatch<float>(TinyConfig(), 3, {3}, 1);
  std::vector<float> a(12), b(12);
  Policy::Cache cache;
  policy.Forward(SerialThreads(), batch.view, &cache, a.data());
  other.Forward(SerialThreads(), batch.view, &cache, b.data());
  EXPECT_EQ(a, b);
}

TEST(CheckpointTest, RoundTripIsExact) {
  budvln::testing::TempDir dir;
  Policy a(TinyConfig());
  ModelConfig other_seed = TinyConfig();
  other_seed.init_seed = 99;
  Policy b(other_seed);
  ASSERT_NE(std::vector<float>(a.params().values().begin(), a.params().values().end()),
            std::vector<float>(b.params().values().begin(), b.params().values().end()));
  b.params().SetTrainable(Group::kHead, false);  // layout differs: loaded by name
  const std::string path = (dir / "ckpt.bin").string();
  SaveCheckpoint(path, a.params());
  LoadCheckpoint(path, &b.params());
  for (size_t id = 0; id < a.params().tensors().size(); ++id) {
    const int64_t n = a.params().tensors()[id].size;
    ASSERT_EQ(0, std::memcmp(a.params().data(int(id)), b.params().data(int(id)), n * 4))
        << a.params().tensors()[id].name;
  }
}

TEST(CheckpointTest, CorruptOrMismatchedFilesAreRejectedAndTheModelIsUnchanged) {
  budvln::testing::TempDir dir;
  Policy a(TinyConfig());
  const std::string good = SerializeCheckpoint(a.params());
  ModelConfig c2 = TinyConfig();
  c2.init_seed = 5;
  Policy target(c2);
  const std::vector<float> keep(target.params().values().begin(), target.params().values().end());
  auto expect_error = [&](const std::string& bytes, const std::string& needle) {
    try {
      ParseCheckpoint(bytes, "x.ckpt", &target.params());
      ADD_FAILURE() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("x.ckpt"), std::string::npos) << e.what();
    }
    EXPECT_EQ(keep,
              std::vector<float>(target.params().values().begin(), target.params().values().end()));
  };
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;  // a value byte
  expect_error(flipped, "checksum");
  expect_error(good.substr(0, good.size() - 100), "checksum");
  expect_error(good.substr(0, 10), "not a budvln checkpoint");
  std::string magic = good;
  magic[0] = 'X';
  expect_error(magic, "bad magic");
  std::string version = good;
  version[8] = 7;
  expect_error(version, "format version 7");
  // Another architecture.
  ModelConfig bigger = TinyConfig();
  bigger.state_hidden = 11;
  Policy other(bigger);
  expect_error(SerializeCheckpoint(other.params()), "architecture");
  // A missing file.
  EXPECT_THROW(LoadCheckpoint((dir / "none.ckpt").string(), &target.params()), Error);
  // The file path is named when loading from disk.
  const std::string path = (dir / "bad.ckpt").string();
  std::ofstream(path, std::ios::binary) << flipped;
  try {
    LoadCheckpoint(path, &target.params());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

// Pretraining without adapters, then LoRA fine-tuning from that checkpoint:
// the base tensors load, the adapters keep their initialisation, and the
// model computes exactly what the checkpoint's did. The reverse, and a base
// of other sizes, stay errors.
// A policy fed by a pretrained encoder (model.rgb_encoder.onnx): no visual
// tensors, the encoder's file hash in both architecture hashes and in the
// checkpoint (format version 2), and a checkpoint of another encoder, or of
// none, refused with a message saying which.
TEST(CheckpointTest, TheEncodersHashIsStoredAndChecked) {
  auto with_encoder = [](uint64_t hash) {
    ModelConfig c = TinyConfig();
    c.rgb_encoder_onnx = "enc.onnx";
    c.encoder_hash = hash;
    c.feature_dim = 16;  // what ResolveEncoders would set
    return c;
  };
  Policy a(with_encoder(0x1234)), b(with_encoder(0x1234)), other(with_encoder(0x9999));
  for (const TensorSpec& t : a.params().tensors()) EXPECT_NE(t.group, Group::kVisual) << t.name;
  EXPECT_TRUE(a.external_encoder());
  EXPECT_EQ(a.EncoderFlopsPerFrame(), 0);
  EXPECT_EQ(a.params().input_hash(), 0x1234u);
  EXPECT_NE(a.params().ArchHash(), other.params().ArchHash());
  ModelConfig unresolved = with_encoder(0);
  EXPECT_THROW(Policy{unresolved}, Error);

  const std::string bytes = SerializeCheckpoint(a.params());
  uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, 2u);
  ParseCheckpoint(bytes, "enc.ckpt", &b.params());
  EXPECT_TRUE(std::equal(a.params().values().begin(), a.params().values().end(),
                         b.params().values().begin()));
  const auto expect_error = [](const std::string& ckpt, Policy* into, const std::string& what) {
    const std::vector<float> keep(into->params().values().begin(), into->params().values().end());
    try {
      ParseCheckpoint(ckpt, "x.ckpt", &into->params());
      ADD_FAILURE() << "expected an Error: " << what;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_TRUE(std::equal(keep.begin(), keep.end(), into->params().values().begin()));
  };
  expect_error(bytes, &other, "another encoder file");
  Policy plain(TinyConfig());
  expect_error(bytes, &plain, "fed by a pretrained encoder");
  expect_error(SerializeCheckpoint(plain.params()), &a, "with its own CNN");
  // A model without an encoder still writes (and reads) format version 1.
  const std::string v1 = SerializeCheckpoint(plain.params());
  std::memcpy(&version, v1.data() + 8, 4);
  EXPECT_EQ(version, 1u);
}

TEST(CheckpointTest, ACheckpointWithoutAdaptersLoadsIntoALoraModel) {
  ModelConfig base = TinyConfig();
  base.init_seed = 21;
  ModelConfig lora = TinyConfig();
  lora.lora_rank = 2;
  lora.lora_targets = {"state_gru.ih", "attn.q", "head.fc1"};
  lora.frozen_groups = {"visual", "instruction", "state", "head"};
  Policy pretrained(base), tuned(lora);
  EXPECT_EQ(tuned.params().BaseArchHash(), pretrained.params().ArchHash());
  EXPECT_EQ(pretrained.params().BaseArchHash(), pretrained.params().ArchHash());
  std::vector<std::vector<float>> adapters;
  for (size_t id = 0; id < tuned.params().tensors().size(); ++id) {
    if (tuned.params().tensors()[id].group != Group::kLora) continue;
    const float* v = tuned.params().data(static_cast<int>(id));
    adapters.emplace_back(v, v + tuned.params().tensors()[id].size);
  }
  ASSERT_EQ(adapters.size(), 6u);
  ParseCheckpoint(SerializeCheckpoint(pretrained.params()), "il.ckpt", &tuned.params());
  size_t k = 0;
  for (size_t id = 0; id < tuned.params().tensors().size(); ++id) {
    const TensorSpec& t = tuned.params().tensors()[id];
    const float* v = tuned.params().data(static_cast<int>(id));
    if (t.group == Group::kLora) {
      EXPECT_EQ(std::vector<float>(v, v + t.size), adapters[k++]) << t.name;
    } else {
      const int src = pretrained.params().Find(t.name);
      ASSERT_GE(src, 0) << t.name;
      EXPECT_EQ(0, std::memcmp(v, pretrained.params().data(src), t.size * sizeof(float))) << t.name;
    }
  }
  auto batch = RandomBatch<float>(base, 4, {4, 3}, 22);
  std::vector<float> l0(4 * 2 * kNumActions), l1(l0.size());
  Policy::Cache c0, c1;
  pretrained.Forward(SerialThreads(), batch.view, &c0, l0.data());
  tuned.Forward(SerialThreads(), batch.view, &c1, l1.data());
  EXPECT_EQ(l0, l1);

  // Adapters would be dropped: an error, the model unchanged.
  Policy plain(base);
  const std::vector<float> keep(plain.params().values().begin(), plain.params().values().end());
  EXPECT_THROW(ParseCheckpoint(SerializeCheckpoint(tuned.params()), "ft.ckpt", &plain.params()),
               Error);
  EXPECT_EQ(keep,
            std::vector<float>(plain.params().values().begin(), plain.params().values().end()));
  // A base of other sizes into a LoRA model: an error naming the architecture.
  ModelConfig wider = base;
  wider.head_hidden += 1;
  Policy other(wider);
  try {
    ParseCheckpoint(SerializeCheckpoint(other.params()), "w.ckpt", &tuned.params());
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("architecture"), std::string::npos) << e.what();
  }
}

TEST(AdamWTest, FrozenGroupsGetNoUpdateAndTrainableOnesDo) {
  ModelConfig c = TinyConfig();
  c.frozen_groups = {"visual", "instruction"};
  Policy policy(c);
  const std::vector<float> before(policy.params().values().begin(), policy.params().values().end());
  AdamWOptions o;
  o.lr = 1e-2;
  AdamW opt(o, policy.params());
  auto batch = RandomBatch<float>(c, 4, {4, 3}, 2);
  Policy::Cache cache;
  Workspace<float> ws;
  std::vector<float> logits(4 * 2 * 4), dl(logits.size(), 0.1f);
  for (int step = 0; step < 3; ++step) {
    std::vector<float> grads(policy.params().size(), 0.f);
    policy.Forward(SerialThreads(), batch.view, &cache, logits.data());
    policy.Backward(SerialThreads(), &ws, batch.view, cache, dl.data(), grads);
    const StepReport r = opt.Step(SerialThreads(), &policy.params(), grads);
    EXPECT_TRUE(r.applied);
    EXPECT_GT(r.grad_norm, 0);
  }
  for (size_t id = 0; id < policy.params().tensors().size(); ++id) {
    const TensorSpec& t = policy.params().tensors()[id];
    const float* now = policy.params().data(int(id));
    bool changed = false;
    // `before` was captured in the same (frozen-last) layout.
    for (int64_t j = 0; j < t.size; ++j) changed |= now[j] != before[t.offset + j];
    const bool frozen = t.group == Group::kVisual || t.group == Group::kInstruction;
    if (frozen) {
      EXPECT_FALSE(changed) << t.name;
    } else if (t.name != "state.action_embed") {  // start-token row only moves a little
      EXPECT_TRUE(changed) << t.name;
    }
  }
}

TEST(AdamWTest, MatchesTheFormulaWithDecayAndClipping) {
  ParamStore<float> p;
  const int w = p.Add("w", Group::kHead, {2}, /*decay=*/true);
  const int b = p.Add("b", Group::kHead, {1}, /*decay=*/false);
  p.data(w)[0] = 1.0f, p.data(w)[1] = -2.0f, p.data(b)[0] = 0.5f;
  AdamWOptions o;
  o.lr = 0.1, o.weight_decay = 0.5, o.grad_clip_norm = 1.0, o.eps = 1e-8;
  AdamW opt(o, p);
  const std::vector<float> g = {3.0f, 0.0f, 4.0f};  // norm 5 -> clipped to 1
  const StepReport r = opt.Step(SerialThreads(), &p, g);
  EXPECT_NEAR(r.grad_norm, 5.0, 1e-12);
  // First step: m_hat = g, v_hat = g^2, update = sign(g) (for g != 0).
  EXPECT_NEAR(p.data(w)[0], 1.0 - 0.1 * (1.0 + 0.5 * 1.0), 1e-6);
  EXPECT_NEAR(p.data(w)[1], -2.0 - 0.1 * (0.0 + 0.5 * -2.0), 1e-6);
  EXPECT_NEAR(p.data(b)[0], 0.5 - 0.1 * 1.0, 1e-6);  // no decay on biases
  // A non-finite gradient changes nothing.
  const std::vector<float> keep(p.values().begin(), p.values().end());
  const std::vector<float> bad = {NAN, 0.f, 1.f};
  const StepReport r2 = opt.Step(SerialThreads(), &p, bad);
  EXPECT_FALSE(r2.applied);
  EXPECT_EQ(keep, std::vector<float>(p.values().begin(), p.values().end()));
  EXPECT_EQ(opt.step(), 1);
}

// Steps `opt` on a fixed pseudo-gradient, `steps` times.
void StepOn(AdamW* opt, ParamStore<float>* p, int steps, float phase) {
  std::vector<float> g(p->size());
  for (int s = 0; s < steps; ++s) {
    for (size_t i = 0; i < g.size(); ++i) g[i] = std::sin(0.37f * float(i) + phase + float(s));
    ASSERT_TRUE(opt->Step(SerialThreads(), p, g).applied);
  }
}

TEST(AdamWTest, RestoredStateContinuesBitwiseLikeAnUninterruptedOptimizer) {
  AdamWOptions o;
  o.lr = 1e-2, o.schedule = LrSchedule::kCosine, o.warmup_steps = 2, o.total_steps = 10;
  Policy a(TinyConfig()), b(TinyConfig());
  AdamW opt_a(o, a.params());
  StepOn(&opt_a, &a.params(), 4, 0.f);
  const std::string state = opt_a.SerializeState();
  b.params().CopyValuesFrom(a.params());
  AdamW opt_b(o, b.params());
  opt_b.RestoreState(state, "state.bin");
  EXPECT_EQ(opt_b.step(), 4);
  StepOn(&opt_a, &a.params(), 3, 1.f);
  StepOn(&opt_b, &b.params(), 3, 1.f);
  const std::vector<float> va(a.params().values().begin(), a.params().values().end());
  const std::vector<float> vb(b.params().values().begin(), b.params().values().end());
  EXPECT_EQ(va, vb);
  EXPECT_EQ(opt_a.SerializeState(), opt_b.SerializeState());
}

TEST(AdamWTest, CorruptOrMismatchedStateIsRejectedAndNothingChanges) {
  Policy policy(TinyConfig());
  AdamW opt(AdamWOptions{}, policy.params());
  StepOn(&opt, &policy.params(), 2, 0.f);
  const std::string good = opt.SerializeState();
  auto message = [](AdamW* target, const std::string& bytes) -> std::string {
    try {
      target->RestoreState(bytes, "opt.bin");
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  AdamW fresh(AdamWOptions{}, policy.params());
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x40;
  EXPECT_NE(message(&fresh, flipped).find("opt.bin: optimizer state checksum"), std::string::npos);
  EXPECT_NE(message(&fresh, good.substr(0, good.size() - 9)).find("truncated"), std::string::npos);
  EXPECT_NE(message(&fresh, "not a state").find("not an optimizer state"), std::string::npos);
  // Another trainable layout (the visual encoder frozen) is refused.
  Policy frozen(TinyConfig());
  frozen.params().SetTrainable(Group::kVisual, false);
  AdamW other(AdamWOptions{}, frozen.params());
  EXPECT_NE(message(&other, good).find("another model or trainable layout"), std::string::npos);
  EXPECT_EQ(fresh.step(), 0);  // every failure left it untouched
  EXPECT_EQ(message(&fresh, good), "");
  EXPECT_EQ(fresh.step(), 2);
}

TEST(AdamWTest, LearningRateSchedules) {
  AdamWOptions o;
  o.lr = 1.0;
  o.schedule = LrSchedule::kConstant;
  EXPECT_EQ(LearningRate(o, 0), 1.0);
  EXPECT_EQ(LearningRate(o, 1000), 1.0);
  o.schedule = LrSchedule::kWarmup;
  o.warmup_steps = 4;
  EXPECT_DOUBLE_EQ(LearningRate(o, 0), 0.25);
  EXPECT_DOUBLE_EQ(LearningRate(o, 3), 1.0);
  EXPECT_DOUBLE_EQ(LearningRate(o, 100), 1.0);
  o.schedule = LrSchedule::kCosine;
  o.total_steps = 14;
  o.min_lr_ratio = 0.1;
  EXPECT_DOUBLE_EQ(LearningRate(o, 1), 0.5);
  EXPECT_DOUBLE_EQ(LearningRate(o, 4), 1.0);
  EXPECT_NEAR(LearningRate(o, 9), 0.55, 1e-12);  // halfway: (1 + 0.1) / 2
  EXPECT_NEAR(LearningRate(o, 14), 0.1, 1e-12);
  EXPECT_NEAR(LearningRate(o, 1000), 0.1, 1e-12);
  ModelConfig c;
  c.lr_schedule = "sawtooth";
  EXPECT_THROW(AdamWOptionsFrom(c, 3e-4, 10), Error);
}

}  // namespace
}  // namespace budvln::model
