// PolicyT::Forward / Backward: whole-trajectory training over a padded,
// time-major batch. The forward pass runs the convolutions over all T*B
// frames at once (they are per image) and everything else one time step at
// a time with the inference code (StepRows), so it reproduces Step() exactly;
// the backward pass then uses whole-batch products.
#include <algorithm>

#include "core/error.h"
#include "model/gemm.h"
#include "model/policy.h"

namespace budvln::model {

namespace {

// The action fed at step t of trajectory b: the one executed at t - 1, or the
// start token at t = 0 and on padded rows.
template <typename T>
int32_t PrevAction(const TrajectoryBatch<T>& batch, int t, int b) {
  if (t == 0 || t > batch.lengths[b]) return kNumActions;
  const int32_t a = batch.actions[int64_t{t - 1} * batch.B + b];
  if (a < 0 || a >= kNumActions) {
    Fail("trajectory {} step {}: action {} is not one of the {} actions", b, t - 1, a, kNumActions);
  }
  return a;
}

}  // namespace

template <typename T>
void PolicyT<T>::Forward(const Threads& th, const TrajectoryBatch<T>& batch, Cache* cache,
                         T* logits) const {
  const ModelConfig& c = config_;
  const int Tn = batch.T_len, B = batch.B;
  BUDVLN_CHECK(Tn >= 1 && B >= 1);
  BUDVLN_CHECK((batch.obs.pixels == nullptr) != (batch.obs.features == nullptr));
  BUDVLN_CHECK(!external_ || batch.obs.features) << "a policy with an ONNX encoder takes features";
  for (int b = 0; b < B; ++b) {
    BUDVLN_CHECK(batch.lengths[b] >= 1 && batch.lengths[b] <= Tn) << batch.lengths[b];
  }
  const int64_t R = int64_t{Tn} * B;
  const int F = c.feature_dim, Ea = c.action_embed_dim, S = c.state_hidden;
  const int A = c.attention_dim, Hi2 = 2 * c.instruction_hidden, L = c.max_instruction_tokens;
  Cache& k = *cache;
  k.T_len = Tn;
  k.B = B;
  // Instructions, one per trajectory (batch 1 each, as ResetEnv does).
  std::vector<int> lengths(B);
  for (int b = 0; b < B; ++b) {
    lengths[b] = InstructionLength(std::span<const int32_t>(
        batch.tokens + int64_t{b} * batch.token_stride, batch.token_stride));
  }
  k.instr.resize(B);
  k.emb.resize(B);
  k.bigru.resize(B);
  th.For(B, [&](int64_t b) {
    std::vector<int32_t> padded(
        batch.tokens + b * batch.token_stride,
        batch.tokens + b * batch.token_stride + std::min(lengths[b], batch.token_stride));
    padded.resize(lengths[b], 0);
    EncodeInstruction(padded.data(), lengths[b], &k.instr[b], &k.emb[b], &k.bigru[b]);
  });
  // CNN over every frame.
  const T* flat = nullptr;
  k.conv.resize(conv_shapes_.size() + 1);
  if (batch.obs.pixels) {
    ConvForward(th, &k.ws, static_cast<int>(R), batch.obs.pixels, k.conv.data());
    flat = k.conv.back().data();
  } else {
    for (auto& a : k.conv) a.clear();
  }
  k.f.resize(R * F);
  k.x.resize(R * (F + Ea));
  k.h.resize(R * S);
  k.state_gru.gates.resize(R * 4 * S);
  k.state_gru.scratch.resize(int64_t{B} * 6 * S);
  k.q.resize(R * A);
  k.p.resize(R * L);
  k.c.resize(R * Hi2);
  k.z.resize(R * (S + Hi2));
  k.u.resize(R * (S + Hi2));
  k.mean.resize(R);
  k.rstd.resize(R);
  k.a1.resize(R * c.head_hidden);
  std::vector<RowInstr> rows(B);
  for (int b = 0; b < B; ++b)
    rows[b] = {k.instr[b].n, k.instr[b].keys.data(), k.instr[b].values.data()};
  std::vector<T> h0(int64_t{B} * S, T(0));
  std::vector<int32_t> prev(B);
  for (int t = 0; t < Tn; ++t) {
    const int64_t r0 = int64_t{t} * B;
    for (int b = 0; b < B; ++b) prev[b] = PrevAction(batch, t, b);
    StepBuffers sb{k.f.data() + r0 * F,
                   k.x.data() + r0 * (F + Ea),
                   k.h.data() + r0 * S,
                   k.state_gru.gates.data() + r0 * 4 * S,
                   k.state_gru.scratch.data(),
                   k.q.data() + r0 * A,
                   k.p.data() + r0 * L,
                   k.c.data() + r0 * Hi2,
                   k.z.data() + r0 * (S + Hi2),
                   k.u.data() + r0 * (S + Hi2),
                   k.mean.data() + r0,
                   k.rstd.data() + r0,
                   k.a1.data() + r0 * c.head_hidden,
                   logits + r0 * kNumActions};
    StepRows(th, B, flat ? flat + r0 * flat_dim_ : nullptr,
             flat ? nullptr : batch.obs.features + r0 * F, prev.data(),
             t == 0 ? h0.data() : k.h.data() + (r0 - B) * S, rows.data(), sb);
  }
}

template <typename T>
void PolicyT<T>::Backward(const Threads& th, Workspace<T>* ws, const TrajectoryBatch<T>& batch,
                          const Cache& k, const T* dlogits, std::span<T> grads) const {
  const ModelConfig& c = config_;
  const int Tn = batch.T_len, B = batch.B;
  BUDVLN_CHECK(k.T_len == Tn && k.B == B) << "Backward needs the cache of its Forward";
  BUDVLN_CHECK_EQ(static_cast<int64_t>(grads.size()), params_.size());
  const int R = Tn * B;
  const int F = c.feature_dim, Ea = c.action_embed_dim, S = c.state_hidden;
  const int A = c.attention_dim, Hi2 = 2 * c.instruction_hidden, L = c.max_instruction_tokens;
  const int Hh = c.head_hidden, D = S + Hi2;
  const Threads* pth = &th;
  // The gradients of the activations, in the call's buffers of `ws`.
  typename Workspace<T>::Buffers& buf = ws->caller();

  // dlogits with padded rows zeroed [R, 4].
  auto& dl = buf.Vector(Role::kBackwardLogits);
  dl.assign(dlogits, dlogits + int64_t{R} * kNumActions);
  for (int t = 0; t < Tn; ++t) {
    for (int b = 0; b < B; ++b) {
      if (t >= batch.lengths[b])
        std::fill_n(dl.data() + (int64_t{t} * B + b) * kNumActions, kNumActions, T(0));
    }
  }
  // Head: logits = fc2 relu(fc1 LayerNorm([h, c])).
  auto& da1 = buf.Vector(Role::kBackwardHidden1);
  auto& du = buf.Vector(Role::kBackwardNormOut);
  auto& dz = buf.Vector(Role::kBackwardNormIn);
  da1.resize(int64_t{R} * Hh);
  du.resize(int64_t{R} * D);
  dz.resize(int64_t{R} * D);
  LinearBackwardParams<T>(pth, Lin(fc2_), LinGrad(fc2_, grads), R, k.a1.data(), dl.data());
  LinearBackwardInput<T>(pth, Lin(fc2_), R, dl.data(), da1.data());
  ReluBackward<T>(int64_t{R} * Hh, k.a1.data(), da1.data());
  LinearBackwardParams<T>(pth, Lin(fc1_), LinGrad(fc1_, grads), R, k.u.data(), da1.data());
  LinearBackwardInput<T>(pth, Lin(fc1_), R, da1.data(), du.data());
  LayerNormBackward<T>(R, D, k.z.data(), params_.data(norm_g_), k.mean.data(), k.rstd.data(),
                       du.data(), dz.data(), params_.grad(grads, norm_g_),
                       params_.grad(grads, norm_b_));
  // Split dz into dh [R, S] and dc [R, 2Hi].
  auto& dh = buf.Vector(Role::kBackwardState);
  auto& dq = buf.Vector(Role::kBackwardQuery);
  dh.resize(int64_t{R} * S);
  dq.resize(int64_t{R} * A);
  for (int r = 0; r < R; ++r)
    std::copy_n(dz.data() + int64_t{r} * D, S, dh.data() + int64_t{r} * S);
  // Attention per trajectory: rows of b in time order, so dK_b, dV_b sums
  // are in a fixed order.
  std::vector<std::vector<T>> dkeys(B), dvalues(B);
  th.For(B, [&](int64_t b) {
    const Instruction& in = k.instr[b];
    dkeys[b].assign(size_t(in.n) * A, T(0));
    dvalues[b].assign(size_t(in.n) * Hi2, T(0));
    std::vector<T> scratch(in.n);
    for (int t = 0; t < batch.lengths[b]; ++t) {
      const int64_t r = int64_t{t} * B + b;
      AttentionBackward<T>(in.n, A, Hi2, k.q.data() + r * A, in.keys.data(), in.values.data(),
                           k.p.data() + r * L, dz.data() + r * D + S, dq.data() + r * A,
                           dkeys[b].data(), dvalues[b].data(), scratch.data());
    }
    for (int t = batch.lengths[b]; t < Tn; ++t) {
      std::fill_n(dq.data() + (int64_t{t} * B + b) * A, A, T(0));
    }
  });
  // q = Wq h.
  LinearBackwardParams<T>(pth, Lin(attn_q_), LinGrad(attn_q_, grads), R, k.h.data(), dq.data());
  LinearBackwardInput<T>(pth, Lin(attn_q_), R, dq.data(), dh.data(), /*accumulate=*/true);

  // Instruction side: K = Wk V, V = BiGRU(embed(tokens)). Serial over b so
  // the parameter gradients add in trajectory order.
  const LinearGrads<T> gk = LinGrad(attn_k_, grads);
  const bool instr_grad = NeedsGrad(
      Group::kInstruction, {&instr_fwd_.ih, &instr_fwd_.hh, &instr_bwd_.ih, &instr_bwd_.hh});
  for (int b = 0; b < B; ++b) {
    const Instruction& in = k.instr[b];
    if (gk.any())
      LinearBackwardParams<T>(nullptr, Lin(attn_k_), gk, in.n, in.values.data(), dkeys[b].data());
    if (!instr_grad) continue;
    std::vector<T> dv = dvalues[b];
    LinearBackwardInput<T>(nullptr, Lin(attn_k_), in.n, dkeys[b].data(), dv.data(), true);
    std::vector<T> demb(size_t(in.n) * c.embed_dim);
    T* dtable = params_.grad(grads, embed_);
    BiGruBackward<T>(nullptr, ws, Gru(instr_fwd_), Gru(instr_bwd_), GruGrad(instr_fwd_, grads),
                     GruGrad(instr_bwd_, grads), in.n, k.emb[b].data(), k.bigru[b], dv.data(),
                     dtable ? demb.data() : nullptr);
    if (dtable) {
      std::vector<int> ids(in.n);
      const int32_t* tok = batch.tokens + int64_t{b} * batch.token_stride;
      for (int i = 0; i < in.n; ++i) ids[i] = i < batch.token_stride ? tok[i] : 0;
      EmbeddingBackward<T>(c.embed_dim, in.n, ids.data(), demb.data(), dtable);
    }
  }

  // Step GRU, backprop through time: x [T, B, F + Ea] -> h [T, B, S]. The
  // frame-feature columns of dx are computed only when the visual encoder
  // takes a gradient (with features given, or the encoder frozen, only the
  // action embedding's columns are).
  const bool visual_grad = batch.obs.pixels && NeedsGrad(Group::kVisual, {&visual_fc_});
  auto& dx = buf.Vector(Role::kBackwardGruIn);
  dx.resize(int64_t{R} * (F + Ea));
  GruSequenceBackward<T>(pth, ws, Gru(state_gru_), GruGrad(state_gru_, grads), Tn, B, k.x.data(),
                         nullptr, k.h.data(), k.state_gru, dh.data(), dx.data(), nullptr,
                         /*reverse=*/false, /*dx_first=*/visual_grad ? 0 : F);
  // Previous-action embedding rows, added in row order.
  if (T* dtable = params_.grad(grads, action_embed_)) {
    for (int r = 0; r < R; ++r) {
      const int prev = PrevAction(batch, r / B, r % B);
      const T* g = dx.data() + int64_t{r} * (F + Ea) + F;
      T* row = dtable + int64_t{prev} * Ea;
      for (int j = 0; j < Ea; ++j) row[j] += g[j];
    }
  }
  // Visual encoder: f = relu(fc(flat)), flat = CNN(pixels).
  if (!visual_grad) return;
  auto& df = buf.Vector(Role::kBackwardFeatures);
  df.resize(int64_t{R} * F);
  for (int r = 0; r < R; ++r)
    std::copy_n(dx.data() + int64_t{r} * (F + Ea), F, df.data() + int64_t{r} * F);
  ReluBackward<T>(int64_t{R} * F, k.f.data(), df.data());
  const T* flat = k.conv.back().data();
  LinearBackwardParams<T>(pth, Lin(visual_fc_), LinGrad(visual_fc_, grads), R, flat, df.data());
  if (!params_.trainable(Group::kVisual)) return;  // only the fc adapter trains
  // dact[l + 1]: gradient of conv layer l's output; one buffer per layer so
  // steady-state calls reuse them.
  std::vector<std::vector<T>>& dact = buf.Layers(Role::kBackwardActs);
  dact.resize(conv_shapes_.size() + 1);
  dact.back().resize(int64_t{R} * flat_dim_);
  LinearBackwardInput<T>(pth, Lin(visual_fc_), R, df.data(), dact.back().data());
  for (int l = static_cast<int>(conv_shapes_.size()) - 1; l >= 0; --l) {
    const ConvShape& s = conv_shapes_[l];
    const T* in = l == 0 ? batch.obs.pixels : k.conv[l].data();
    if (l > 0) dact[l].resize(int64_t{R} * s.in_size());
    Conv2dBackward<T>(th, ws, s, R, params_.data(conv_w_[l]), in, k.conv[l + 1].data(),
                      dact[l + 1].data(), l > 0 ? dact[l].data() : nullptr,
                      params_.grad(grads, conv_w_[l]), params_.grad(grads, conv_b_[l]), true);
  }
}

template void PolicyT<float>::Forward(const Threads&, const TrajectoryBatch<float>&, Cache*,
                                      float*) const;
template void PolicyT<double>::Forward(const Threads&, const TrajectoryBatch<double>&, Cache*,
                                       double*) const;
template void PolicyT<float>::Backward(const Threads&, Workspace<float>*,
                                       const TrajectoryBatch<float>&, const Cache&, const float*,
                                       std::span<float>) const;
template void PolicyT<double>::Backward(const Threads&, Workspace<double>*,
                                        const TrajectoryBatch<double>&, const Cache&, const double*,
                                        std::span<double>) const;

}  // namespace budvln::model
