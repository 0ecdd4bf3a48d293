#include "model/policy.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"

namespace budvln::model {

void FrameToInput(const uint8_t* rgb, const uint16_t* depth, int height, int width, float* chw) {
  BUDVLN_CHECK(rgb != nullptr || depth != nullptr);
  const int64_t plane = int64_t{height} * width;
  if (rgb != nullptr) {
    for (int64_t i = 0; i < plane; ++i) {
      for (int c = 0; c < 3; ++c) chw[c * plane + i] = rgb[i * 3 + c] * (1.0f / 255.0f);
    }
    chw += 3 * plane;
  }
  if (depth != nullptr) {
    for (int64_t i = 0; i < plane; ++i) chw[i] = depth[i] * (1.0f / 65535.0f);
  }
}

void DepthToWire(std::span<const float> metres, double max_depth_m, uint16_t* out) {
  BUDVLN_CHECK(max_depth_m > 0);
  const float scale = static_cast<float>(65535.0 / max_depth_m);
  for (size_t i = 0; i < metres.size(); ++i) {
    // NaN (never rendered, but never trusted either) reads as the nearest.
    const float d = std::isnan(metres[i]) ? 0.f : metres[i];
    out[i] = static_cast<uint16_t>(std::lround(std::clamp(d * scale, 0.f, 65535.f)));
  }
}

template <typename T>
PolicyT<T>::PolicyT(const ModelConfig& config) : config_(config) {
  const ModelConfig& c = config_;
  external_ = !c.rgb_encoder_onnx.empty();
  if (external_ && c.inputs != "rgb") {
    Fail("model.inputs: {} with model.rgb_encoder.onnx set: an ONNX encoder sees RGB only",
         c.inputs);
  }
  if (external_) {
    // The encoder's features are f_t: no CNN, no projection.
    if (c.encoder_hash == 0) {
      Fail("model.rgb_encoder.onnx: {}: the encoder was not loaded (ResolveEncoders)",
           c.rgb_encoder_onnx);
    }
    params_.SetInputHash(c.encoder_hash);
  } else {
    AddVisualGroup();
  }
  const int F = c.feature_dim, E = c.embed_dim, Hi = c.instruction_hidden, S = c.state_hidden;
  const int A = c.attention_dim, Ea = c.action_embed_dim;
  embed_ = params_.Add("instr.embed", Group::kInstruction, {c.vocab_size, E}, false);
  instr_fwd_ = AddGru("instr_gru.fwd", Group::kInstruction, E, Hi);
  instr_bwd_ = AddGru("instr_gru.bwd", Group::kInstruction, E, Hi);
  action_embed_ = params_.Add("state.action_embed", Group::kState, {kNumActions + 1, Ea}, false);
  state_gru_ = AddGru("state_gru", Group::kState, F + Ea, S);
  attn_q_ = AddLinear("attn.q", Group::kHead, S, A, true);
  attn_k_ = AddLinear("attn.k", Group::kHead, 2 * Hi, A, true);
  norm_g_ = params_.Add("head.norm.g", Group::kHead, {S + 2 * Hi}, false);
  norm_b_ = params_.Add("head.norm.b", Group::kHead, {S + 2 * Hi}, false);
  fc1_ = AddLinear("head.fc1", Group::kHead, S + 2 * Hi, c.head_hidden, true);
  fc2_ = AddLinear("head.fc2", Group::kHead, c.head_hidden, kNumActions, true);

  // LoRA adapters on the chosen linear maps.
  if (c.lora_rank > 0) {
    std::vector<std::pair<std::string, LinearIds*>> linears = {{"visual.fc", &visual_fc_},
                                                               {"instr_gru.fwd.ih", &instr_fwd_.ih},
                                                               {"instr_gru.fwd.hh", &instr_fwd_.hh},
                                                               {"instr_gru.bwd.ih", &instr_bwd_.ih},
                                                               {"instr_gru.bwd.hh", &instr_bwd_.hh},
                                                               {"state_gru.ih", &state_gru_.ih},
                                                               {"state_gru.hh", &state_gru_.hh},
                                                               {"attn.q", &attn_q_},
                                                               {"attn.k", &attn_k_},
                                                               {"head.fc1", &fc1_},
                                                               {"head.fc2", &fc2_}};
    for (const std::string& target : c.lora_targets) {
      auto it = std::find_if(linears.begin(), linears.end(),
                             [&](const auto& l) { return l.first == target; });
      if (it == linears.end()) Fail("model.lora_targets: unknown linear map '{}'", target);
      if (external_ && target == "visual.fc") {
        Fail("model.lora_targets: visual.fc does not exist with model.rgb_encoder.onnx set");
      }
      LinearIds* ids = it->second;
      if (ids->lora_a >= 0) Fail("model.lora_targets: '{}' listed twice", target);
      ids->lora_a = params_.Add(target + ".lora_a", Group::kLora, {c.lora_rank, ids->in}, false);
      ids->lora_b = params_.Add(target + ".lora_b", Group::kLora, {ids->out, c.lora_rank}, false);
    }
  }
  Initialise();
  for (const std::string& g : c.frozen_groups) {
    auto group = GroupFromName(g);
    if (!group) Fail("model.frozen_groups: unknown group '{}'", g);
    params_.SetTrainable(*group, false);
  }
}

template <typename T>
void PolicyT<T>::AddVisualGroup() {
  const ModelConfig& c = config_;
  if (c.conv_channels.empty()) Fail("model.conv_channels: at least one conv layer is needed");
  ConvShape s;
  s.in_c = c.input_channels();
  s.in_h = c.image_height;
  s.in_w = c.image_width;
  for (size_t l = 0; l < c.conv_channels.size(); ++l) {
    s.out_c = c.conv_channels[l];
    s.kernel = c.conv_kernel;
    s.stride = c.conv_stride;
    s.pad = c.conv_kernel / 2;
    conv_shapes_.push_back(s);
    const std::string name = "visual.conv" + std::to_string(l);
    conv_w_.push_back(
        params_.Add(name + ".w", Group::kVisual, {s.out_c, s.in_c, s.kernel, s.kernel}, true));
    conv_b_.push_back(params_.Add(name + ".b", Group::kVisual, {s.out_c}, false));
    ConvShape next;
    next.in_c = s.out_c;
    next.in_h = s.out_h();
    next.in_w = s.out_w();
    s = next;
  }
  flat_dim_ = static_cast<int>(conv_shapes_.back().out_size());
  visual_fc_ = AddLinear("visual.fc", Group::kVisual, flat_dim_, c.feature_dim, true);
}

template <typename T>
typename PolicyT<T>::LinearIds PolicyT<T>::AddLinear(const std::string& name, Group group, int in,
                                                     int out, bool bias) {
  LinearIds ids;
  ids.in = in;
  ids.out = out;
  ids.w = params_.Add(name + ".w", group, {out, in}, true);
  if (bias) ids.b = params_.Add(name + ".b", group, {out}, false);
  return ids;
}

template <typename T>
typename PolicyT<T>::GruIds PolicyT<T>::AddGru(const std::string& name, Group group, int in,
                                               int hidden) {
  GruIds ids;
  ids.ih = AddLinear(name + ".ih", group, in, 3 * hidden, true);
  ids.hh = AddLinear(name + ".hh", group, hidden, 3 * hidden, true);
  return ids;
}

template <typename T>
void PolicyT<T>::Initialise() {
  // PyTorch-like defaults: U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and
  // biases (GRUs use 1/sqrt(hidden)), N(0, 1) embeddings, LayerNorm (1, 0),
  // LoRA A uniform and B zero (so a fresh adapter leaves the model unchanged).
  // Each tensor draws from its own named stream: the values do not depend on
  // which other tensors exist.
  for (int id = 0; id < static_cast<int>(params_.tensors().size()); ++id) {
    const TensorSpec& t = params_.tensors()[id];
    Rng rng = Rng::Stream(config_.init_seed, t.name);
    T* v = params_.data(id);
    const auto ends_with = [&](std::string_view suffix) {
      return t.name.size() >= suffix.size() &&
             t.name.compare(t.name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    if (ends_with(".lora_b") || ends_with("norm.b")) continue;  // zeros
    if (ends_with("norm.g")) {
      std::fill_n(v, t.size, T(1));
      continue;
    }
    if (t.name == "instr.embed" || t.name == "state.action_embed") {
      for (int64_t j = 0; j < t.size; ++j) v[j] = static_cast<T>(rng.Normal());
      continue;
    }
    double bound = 0;
    if (t.name.rfind("instr_gru", 0) == 0 || t.name.rfind("state_gru", 0) == 0) {
      const int hidden =
          t.name.rfind("instr_gru", 0) == 0 ? config_.instruction_hidden : config_.state_hidden;
      bound = 1.0 / std::sqrt(double(hidden));
    } else {
      // fan_in of the weight this tensor belongs to: its own last dims, or
      // for a bias the matching weight's.
      int64_t fan_in = 1;
      if (ends_with(".b")) {
        const int w = params_.Find(t.name.substr(0, t.name.size() - 2) + ".w");
        BUDVLN_CHECK_GE(w, 0) << t.name;
        fan_in = params_.tensors()[w].size / params_.tensors()[w].shape[0];
      } else {
        fan_in = t.size / t.shape[0];
      }
      bound = 1.0 / std::sqrt(double(fan_in));
    }
    for (int64_t j = 0; j < t.size; ++j) v[j] = static_cast<T>(rng.Uniform(-bound, bound));
  }
}

template <typename T>
LinearParams<T> PolicyT<T>::Lin(const LinearIds& ids) const {
  LinearParams<T> p;
  p.in = ids.in;
  p.out = ids.out;
  p.w = params_.data(ids.w);
  p.b = ids.b >= 0 ? params_.data(ids.b) : nullptr;
  if (ids.lora_a >= 0) {
    p.rank = config_.lora_rank;
    p.scale = static_cast<T>(config_.lora_alpha / config_.lora_rank);
    p.lora_a = params_.data(ids.lora_a);
    p.lora_b = params_.data(ids.lora_b);
  }
  return p;
}

template <typename T>
LinearGrads<T> PolicyT<T>::LinGrad(const LinearIds& ids, std::span<T> grads) const {
  LinearGrads<T> g;
  g.w = params_.grad(grads, ids.w);
  g.b = ids.b >= 0 ? params_.grad(grads, ids.b) : nullptr;
  if (ids.lora_a >= 0) {
    g.lora_a = params_.grad(grads, ids.lora_a);
    g.lora_b = params_.grad(grads, ids.lora_b);
  }
  return g;
}

template <typename T>
GruParams<T> PolicyT<T>::Gru(const GruIds& ids) const {
  GruParams<T> p;
  p.in = ids.ih.in;
  p.hidden = ids.hh.in;
  p.ih = Lin(ids.ih);
  p.hh = Lin(ids.hh);
  return p;
}

template <typename T>
GruGrads<T> PolicyT<T>::GruGrad(const GruIds& ids, std::span<T> grads) const {
  return {LinGrad(ids.ih, grads), LinGrad(ids.hh, grads)};
}

template <typename T>
bool PolicyT<T>::NeedsGrad(Group group, std::initializer_list<const LinearIds*> linears) const {
  if (params_.trainable(group)) return true;
  if (!params_.trainable(Group::kLora)) return false;
  for (const LinearIds* l : linears) {
    if (l->lora_a >= 0) return true;
  }
  return false;
}

template <typename T>
int64_t PolicyT<T>::EncoderFlopsPerFrame() const {
  if (external_) return 0;  // the ONNX encoder's cost is not the policy's
  int64_t macs = int64_t{flat_dim_} * config_.feature_dim;
  for (const ConvShape& s : conv_shapes_) macs += s.macs();
  return 2 * macs;
}

template <typename T>
int64_t PolicyT<T>::ForwardFlopsPerStep(int tokens) const {
  const ModelConfig& c = config_;
  const int S = c.state_hidden, Hi2 = 2 * c.instruction_hidden;
  int64_t macs = 0;
  macs += int64_t{3} * S * (c.feature_dim + c.action_embed_dim + S);
  macs += int64_t{S} * c.attention_dim + int64_t{tokens} * (c.attention_dim + Hi2);
  macs += int64_t{S + Hi2} * c.head_hidden + int64_t{c.head_hidden} * kNumActions;
  return EncoderFlopsPerFrame() + 2 * macs;
}

template <typename T>
int PolicyT<T>::InstructionLength(std::span<const int32_t> tokens) const {
  int n = static_cast<int>(tokens.size());
  while (n > 0 && tokens[n - 1] == 0) --n;
  if (n > config_.max_instruction_tokens) {
    Fail("instruction of {} tokens is longer than model.max_instruction_tokens = {}", n,
         config_.max_instruction_tokens);
  }
  for (int i = 0; i < n; ++i) {
    if (tokens[i] < 0 || tokens[i] >= config_.vocab_size) {
      Fail("instruction token {} at position {} is outside model.vocab_size = {}", tokens[i], i,
           config_.vocab_size);
    }
  }
  return std::max(n, 1);  // an empty instruction is one PAD token
}

template <typename T>
void PolicyT<T>::EncodeInstruction(const int32_t* tokens, int n, Instruction* out,
                                   std::vector<T>* emb, BiGruCache<T>* cache) const {
  const int E = config_.embed_dim, Hi2 = 2 * config_.instruction_hidden;
  std::vector<int> ids(n);
  for (int i = 0; i < n; ++i) ids[i] = tokens ? tokens[i] : 0;
  emb->resize(size_t(n) * E);
  // ids [n] -> emb [n, E] -> V [n, 2Hi] -> K [n, A]
  EmbeddingForward<T>(params_.data(embed_), E, n, ids.data(), emb->data());
  out->n = n;
  out->values.resize(size_t(n) * Hi2);
  out->keys.resize(size_t(n) * config_.attention_dim);
  BiGruForward<T>(nullptr, Gru(instr_fwd_), Gru(instr_bwd_), n, emb->data(), out->values.data(),
                  cache);
  LinearForward<T>(nullptr, Lin(attn_k_), n, out->values.data(), out->keys.data());
}

template <typename T>
void PolicyT<T>::ConvForward(const Threads& th, Workspace<T>* ws, int N, const T* pixels,
                             std::vector<T>* acts) const {
  // acts[l + 1] [N, C_l, H_l, W_l] = relu(conv_l(acts[l])); acts[0] unused (input = pixels).
  const T* in = pixels;
  for (size_t l = 0; l < conv_shapes_.size(); ++l) {
    const ConvShape& s = conv_shapes_[l];
    acts[l + 1].resize(size_t(N) * s.out_size());
    Conv2dForward<T>(th, ws, s, N, params_.data(conv_w_[l]), params_.data(conv_b_[l]), in,
                     acts[l + 1].data(), true);
    in = acts[l + 1].data();
  }
}

template <typename T>
void PolicyT<T>::EncodeFrames(const Threads& th, Workspace<T>* ws, int N, const T* pixels,
                              T* features) const {
  BUDVLN_CHECK(!external_) << "the features of model.rgb_encoder.onnx come from OnnxEncoder";
  std::vector<std::vector<T>>& acts = ws->caller().Layers(Role::kPolicyActs);
  acts.resize(conv_shapes_.size() + 1);
  ConvForward(th, ws, N, pixels, acts.data());
  // flat [N, flat] -> features [N, F]
  LinearForward<T>(&th, Lin(visual_fc_), N, acts.back().data(), features);
  ReluForward<T>(int64_t{N} * config_.feature_dim, features);
}

template <typename T>
void PolicyT<T>::StepRows(const Threads& th, int M, const T* flat, const T* features,
                          const int32_t* prev_actions, const T* h_prev, const RowInstr* instr,
                          const StepBuffers& b) const {
  const ModelConfig& c = config_;
  const int F = c.feature_dim, Ea = c.action_embed_dim, S = c.state_hidden;
  const int A = c.attention_dim, Hi2 = 2 * c.instruction_hidden, L = c.max_instruction_tokens;
  // f [M, F] = relu(fc(flat [M, flat])) or the given features.
  if (flat) {
    LinearForward<T>(&th, Lin(visual_fc_), M, flat, b.f);
    ReluForward<T>(int64_t{M} * F, b.f);
  } else {
    std::copy_n(features, size_t(M) * F, b.f);
  }
  // x [M, F + Ea] = [f, E_act[prev]]
  const T* table = params_.data(action_embed_);
  for (int i = 0; i < M; ++i) {
    T* xi = b.x + int64_t{i} * (F + Ea);
    std::copy_n(b.f + int64_t{i} * F, F, xi);
    std::copy_n(table + int64_t{prev_actions[i]} * Ea, Ea, xi + F);
  }
  // h [M, S] = GRU(x, h_prev)
  GruStepForward<T>(&th, Gru(state_gru_), M, b.x, h_prev, b.h, b.gates, b.gscratch);
  // q [M, A]; per row p [L] (first n used), c [2Hi]
  LinearForward<T>(&th, Lin(attn_q_), M, b.h, b.q);
  th.For(M, [&](int64_t i) {
    AttentionForward<T>(instr[i].n, A, Hi2, b.q + i * A, instr[i].keys, instr[i].values,
                        b.p + i * L, b.c + i * Hi2);
  });
  // z [M, S + 2Hi] = [h, c] -> u = LayerNorm(z) -> a1 = relu(fc1 u) -> logits = fc2 a1
  for (int i = 0; i < M; ++i) {
    std::copy_n(b.h + int64_t{i} * S, S, b.z + int64_t{i} * (S + Hi2));
    std::copy_n(b.c + int64_t{i} * Hi2, Hi2, b.z + int64_t{i} * (S + Hi2) + S);
  }
  LayerNormForward<T>(M, S + Hi2, b.z, params_.data(norm_g_), params_.data(norm_b_), b.u, b.mean,
                      b.rstd);
  LinearForward<T>(&th, Lin(fc1_), M, b.u, b.a1);
  ReluForward<T>(int64_t{M} * c.head_hidden, b.a1);
  LinearForward<T>(&th, Lin(fc2_), M, b.a1, b.logits);
}

template <typename T>
typename PolicyT<T>::InferenceState PolicyT<T>::NewState(int B) const {
  BUDVLN_CHECK_GE(B, 1);
  InferenceState s;
  s.B = B;
  s.h.assign(size_t(B) * config_.state_hidden, T(0));
  s.prev_action.assign(B, kNumActions);
  s.instr.resize(B);
  s.ready.assign(B, 0);
  return s;
}

template <typename T>
void PolicyT<T>::ResetEnv(const Threads& /*th*/, InferenceState* state, int env,
                          std::span<const int32_t> tokens) const {
  BUDVLN_CHECK(env >= 0 && env < state->B) << env;
  const int n = InstructionLength(tokens);
  std::vector<T> emb;
  BiGruCache<T> cache;
  std::vector<int32_t> padded(tokens.begin(), tokens.begin() + std::min<size_t>(n, tokens.size()));
  padded.resize(n, 0);
  EncodeInstruction(padded.data(), n, &state->instr[env], &emb, &cache);
  std::fill_n(state->h.data() + int64_t{env} * config_.state_hidden, config_.state_hidden, T(0));
  state->prev_action[env] = kNumActions;
  state->ready[env] = 1;
}

template <typename T>
void PolicyT<T>::Step(const Threads& th, InferenceState* state, const StepObs<T>& obs,
                      T* logits) const {
  BUDVLN_CHECK((obs.pixels == nullptr) != (obs.features == nullptr));
  BUDVLN_CHECK(!external_ || obs.features) << "a policy with an ONNX encoder takes features";
  const ModelConfig& c = config_;
  const int B = state->B, S = c.state_hidden, Hi2 = 2 * c.instruction_hidden;
  for (int i = 0; i < B; ++i) {
    BUDVLN_CHECK(state->ready[i]) << "env " << i << " not reset or its action not recorded";
  }
  const T* flat = nullptr;
  if (obs.pixels) {
    state->acts.resize(conv_shapes_.size() + 1);
    ConvForward(th, &state->ws, B, obs.pixels, state->acts.data());
    flat = state->acts.back().data();
  }
  const int widths[] = {
      c.feature_dim,   c.feature_dim + c.action_embed_dim, S,   4 * S,
      6 * S,  // GRU scratch
      c.attention_dim, c.max_instruction_tokens,           Hi2, S + Hi2, S + Hi2, 1, 1,
      c.head_hidden};
  int64_t total = 0;
  for (int w : widths) total += int64_t{B} * w;
  state->scratch.resize(total);
  T* ptrs[13];
  T* cur = state->scratch.data();
  for (int k = 0; k < 13; ++k) {
    ptrs[k] = cur;
    cur += int64_t{B} * widths[k];
  }
  std::vector<T>& h_new = state->h_new;
  h_new.resize(size_t(B) * S);
  StepBuffers b{ptrs[0], ptrs[1], h_new.data(), ptrs[3],  ptrs[4],  ptrs[5],  ptrs[6],
                ptrs[7], ptrs[8], ptrs[9],      ptrs[10], ptrs[11], ptrs[12], logits};
  std::vector<RowInstr> rows(B);
  for (int i = 0; i < B; ++i) {
    rows[i] = {state->instr[i].n, state->instr[i].keys.data(), state->instr[i].values.data()};
  }
  StepRows(th, B, flat, obs.features, state->prev_action.data(), state->h.data(), rows.data(), b);
  state->h.swap(h_new);
  std::fill(state->ready.begin(), state->ready.end(), 0);
}

template <typename T>
void PolicyT<T>::RecordActions(InferenceState* state, std::span<const int32_t> actions) const {
  BUDVLN_CHECK_EQ(static_cast<int>(actions.size()), state->B);
  for (int i = 0; i < state->B; ++i) {
    BUDVLN_CHECK(actions[i] >= 0 && actions[i] < kNumActions) << actions[i];
    state->prev_action[i] = actions[i];
    state->ready[i] = 1;
  }
}

template class PolicyT<float>;
template class PolicyT<double>;

}  // namespace budvln::model
