// The navigation policy pi(a_t | instruction, o_0..o_t, a_0..a_{t-1}),
// cross-modal in the spirit of VLN-CE's CMA:
//
//   frame [C, H, W] -> conv+ReLU x L -> fc+ReLU -> f_t [F]        (group visual)
//     (C: 3 for RGB, 1 for depth, 4 for both; model.inputs)
//   tokens [n] -> embedding -> BiGRU -> V [n, 2Hi] -> K = Wk V [n, A]
//                                                   (instruction; Wk is head)
//   x_t = [f_t, E_act[a_{t-1}]] -> GRU -> h_t [S]                 (state)
//   q_t = Wq h_t; c_t = attention(q_t, K, V) [2Hi]
//   [h_t, c_t] -> LayerNorm -> fc1+ReLU -> fc2 -> logits_t [4]     (head)
//
// Two ways to run it that give the same numbers (bitwise for the same batch
// size B): batched inference, one Step() per time step for B envs with the
// recurrent state in an InferenceState, and whole-trajectory training over a
// padded time-major batch: Forward() then Backward() from dloss/dlogits.
// Everything after the convolutions runs per time step with B rows in both
// modes, and convolutions are per image, which is what makes them agree.
//
// Frozen encoder: with the visual group frozen, actors can call
// EncodeFrames() and ship the features; Step() and Forward() then take
// features instead of pixels (same numbers as feeding the pixels).
// Pretrained encoder (model.rgb_encoder.onnx, model/onnx_encoder.h): the
// policy has no visual group at all; f_t is the OnnxEncoder's output
// (feature_dim of them), which Step() and Forward() always take.
//
// Memory: a call writes nothing but its outputs and an object its caller
// owns, allocated on first use and reused (workspace.h): ResetEnv and Step
// the InferenceState, Forward the Cache, EncodeFrames and Backward the
// Workspace given next to the Threads (Backward leaves the Cache as Forward
// left it).
//
// Thread safety: a Policy is immutable during Step/Forward/Backward/
// EncodeFrames, which are const and may run concurrently on different
// states, caches and workspaces. Changing params() needs exclusive access.
// A Policy is copyable: a copy is an independent frozen reference.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/records.h"
#include "model/conv.h"
#include "model/gru.h"
#include "model/model_config.h"
#include "model/params.h"
#include "model/workspace.h"

namespace budvln::model {

// One frame as the CNN's input, CHW floats in [0, 1] [C, h, w]: the RGB
// channels (HWC uint8 [h, w, 3], / 255) when `rgb` is given, then the depth
// channel (uint16 [h, w] as DepthToWire made it, / 65535) when `depth` is.
// Pass exactly what the policy's model.inputs use (C = input_channels()).
void FrameToInput(const uint8_t* rgb, const uint16_t* depth, int height, int width, float* chw);

// Depth in metres -> the 16 bits rollouts carry: clipped to
// [0, max_depth_m], divided by max_depth_m (VLN-CE's normalisation between a
// minimum depth of 0 and the maximum) and rounded to x * 65535. Actors feed
// their policy these values too, so inference and training see the same.
void DepthToWire(std::span<const float> metres, double max_depth_m, uint16_t* out);

// One step's observations for M rows: exactly one of the two is set.
template <typename T>
struct StepObs {
  const T* pixels = nullptr;    // [M, C, H, W] from FrameToInput
  const T* features = nullptr;  // [M, F], from EncodeFrames()
};

// A padded, time-major batch of B trajectories of at most T steps. Step t of
// trajectory b is row t * B + b. Padded rows (t >= lengths[b]) are ignored;
// their inputs must be finite (zeros are fine). Pointers are borrowed and must
// stay valid until Backward() returns.
template <typename T>
struct TrajectoryBatch {
  int T_len = 0, B = 0;
  const int32_t* lengths = nullptr;  // [B], each in [1, T]
  StepObs<T> obs;                    // [T, B, ...]
  // Action executed at each step [T, B]; the previous action fed at step t is
  // actions[t-1] (a start token at t = 0). Padded entries are ignored.
  const int32_t* actions = nullptr;
  const int32_t* tokens = nullptr;  // [B, token_stride], zero padded
  int token_stride = 0;
};

template <typename T>
class PolicyT {
 public:
  // Throws Error naming the key when the config is inconsistent (frame too
  // small for the CNN, unknown LoRA target or group).
  explicit PolicyT(const ModelConfig& config);

  const ModelConfig& config() const { return config_; }
  ParamStore<T>& params() { return params_; }
  const ParamStore<T>& params() const { return params_; }
  int feature_dim() const { return config_.feature_dim; }
  // f_t comes from an OnnxEncoder (model.rgb_encoder.onnx), not from pixels.
  bool external_encoder() const { return external_; }
  // Floats of one frame's input [C, H, W] (C = model.inputs' channels).
  int64_t frame_size() const {
    return int64_t{config_.input_channels()} * config_.image_height * config_.image_width;
  }
  // Forward multiply-adds x2 per step (instruction encoding excluded; the
  // attention counted at `tokens` instruction tokens).
  int64_t ForwardFlopsPerStep(int tokens) const;
  // The visual encoder's share of it: CNN and projection, per frame.
  int64_t EncoderFlopsPerFrame() const;

  // ---- Frozen-encoder features -------------------------------------------
  // pixels [N, 3, H, W] -> features [N, F], with scratch in `ws`.
  void EncodeFrames(const Threads& th, Workspace<T>* ws, int N, const T* pixels, T* features) const;

  // ---- Batched inference -----------------------------------------------------
  struct Instruction {
    int n = 0;
    std::vector<T> values, keys;  // [n, 2Hi], [n, A]
  };
  // Recurrent state of B envs and the scratch of their steps. Owned by the
  // caller, one per actor; movable, not copyable.
  struct InferenceState {
    int B = 0;
    std::vector<T> h;                  // [B, S]
    std::vector<int32_t> prev_action;  // [B]; kNumActions = start
    std::vector<Instruction> instr;    // [B]
    std::vector<uint8_t> ready;        // env was reset and its last action recorded
    std::vector<T> scratch, h_new;     // step buffers
    std::vector<std::vector<T>> acts;  // conv activations
    Workspace<T> ws;                   // the convolutions' scratch
  };
  InferenceState NewState(int B) const;
  // Starts a new episode in env `env`: encodes the instruction (zero padded
  // tokens; trailing zeros are padding), clears the recurrent state. Throws
  // Error on a token outside the vocabulary or an instruction longer than
  // model.max_instruction_tokens.
  void ResetEnv(const Threads& th, InferenceState* state, int env,
                std::span<const int32_t> tokens) const;
  // One step for all B envs: logits [B, 4]. Every env must have been reset
  // and, after its previous Step, had its action recorded (CHECKed).
  void Step(const Threads& th, InferenceState* state, const StepObs<T>& obs, T* logits) const;
  // The actions the envs executed after the last Step [B]. Per time step an
  // actor calls Step, then RecordActions for all B envs, then ResetEnv for
  // the envs whose episode ended (a reset clears the recorded action).
  // The last two do no heavy work; Step costs ForwardFlopsPerStep() * B.
  void RecordActions(InferenceState* state, std::span<const int32_t> actions) const;

  // ---- Training ------------------------------------------------------------------
  class Cache;  // activations kept between Forward and Backward
  // logits [T, B, 4] for every step (padded rows too). Throws Error on bad
  // tokens. `cache` may be reused across calls (buffers are resized).
  void Forward(const Threads& th, const TrajectoryBatch<T>& batch, Cache* cache, T* logits) const;
  // dlogits [T, B, 4] (padded rows ignored) -> parameter gradients ADDED into
  // grads (slab-shaped: params().size() values; frozen tensors untouched).
  // The batch and cache must be those of the preceding Forward, which
  // Backward only reads; its scratch is in `ws` (one call at a time per
  // Workspace; reuse one per learner thread).
  void Backward(const Threads& th, Workspace<T>* ws, const TrajectoryBatch<T>& batch,
                const Cache& cache, const T* dlogits, std::span<T> grads) const;

 private:
  struct LinearIds {
    int w = -1, b = -1, lora_a = -1, lora_b = -1, in = 0, out = 0;
  };
  struct GruIds {
    LinearIds ih, hh;
  };
  // The instruction a row attends to.
  struct RowInstr {
    int n = 0;
    const T* keys = nullptr;    // [n, A]
    const T* values = nullptr;  // [n, 2Hi]
  };
  // Buffers of M rows of one time step (row-major, each [M, width]).
  struct StepBuffers {
    T *f, *x, *h, *gates, *gscratch /* [M, 6S] */, *q, *p, *c, *z, *u, *mean, *rstd, *a1, *logits;
  };

  void AddVisualGroup();  // the CNN's tensors and shapes, then visual.fc
  LinearIds AddLinear(const std::string& name, Group group, int in, int out, bool bias);
  GruIds AddGru(const std::string& name, Group group, int in, int hidden);
  void Initialise();
  LinearParams<T> Lin(const LinearIds& ids) const;
  LinearGrads<T> LinGrad(const LinearIds& ids, std::span<T> grads) const;
  GruParams<T> Gru(const GruIds& ids) const;
  GruGrads<T> GruGrad(const GruIds& ids, std::span<T> grads) const;
  int InstructionLength(std::span<const int32_t> tokens) const;
  void EncodeInstruction(const int32_t* tokens, int n, Instruction* out, std::vector<T>* emb,
                         BiGruCache<T>* cache) const;
  // Conv stack over N images: acts[l] [N, C_l, H_l, W_l] (acts[0] = input).
  void ConvForward(const Threads& th, Workspace<T>* ws, int N, const T* pixels,
                   std::vector<T>* acts) const;
  // Everything after the CNN for M rows of one time step.
  void StepRows(const Threads& th, int M, const T* flat, const T* features,
                const int32_t* prev_actions, const T* h_prev, const RowInstr* instr,
                const StepBuffers& b) const;
  bool NeedsGrad(Group group, std::initializer_list<const LinearIds*> linears) const;

  ModelConfig config_;
  bool external_ = false;  // an ONNX encoder provides f_t
  ParamStore<T> params_;
  std::vector<ConvShape> conv_shapes_;
  int flat_dim_ = 0;
  std::vector<int> conv_w_, conv_b_;
  int embed_ = -1, action_embed_ = -1, norm_g_ = -1, norm_b_ = -1;
  LinearIds visual_fc_, attn_q_, attn_k_, fc1_, fc2_;
  GruIds instr_fwd_, instr_bwd_, state_gru_;
};

using Policy = PolicyT<float>;

}  // namespace budvln::model

namespace budvln::model {

// Activations of one Forward, for its Backward, and the Forward's scratch.
// Opaque to callers; reuse one per learner thread to avoid reallocation.
template <typename T>
class PolicyT<T>::Cache {
 public:
  Cache() = default;

 private:
  friend class PolicyT<T>;
  int T_len = 0, B = 0;
  std::vector<std::vector<T>> conv;  // per conv layer output [T*B, C, H, W]; [0] unused
  std::vector<T> f, x, h, q, p, c, z, u, mean, rstd, a1;  // [T*B, ...]
  GruCache<T> state_gru;                                  // gates [T, B, 4S]
  std::vector<Instruction> instr;                         // [B]
  std::vector<std::vector<T>> emb;                        // [B][n, E]
  std::vector<BiGruCache<T>> bigru;                       // [B]
  Workspace<T> ws;                                        // the convolutions' scratch
};

}  // namespace budvln::model
