// ActorCore: M env copies stepped together with one batched policy call per
// step. Transport-free, so the protocols can be run and tested directly; the
// ActorLoop (actor_loop.h) connects it to the task, rollout, weights, status
// and control topics.
//
//   Offer(task) -> a free EpisodeRunner begins it
//   Tick():  free runners take GRPO group members nobody has started yet
//            (actors.help_groups), so a group's members run side by side
//            -> render every active runner's view (parallel over runners):
//               RGB, depth or both, as model.inputs says the policy sees
//               it; depth goes to 16 bits (model::DepthToWire) at once, so
//               the policy and the rollout see the same values
//            -> features (frozen encoder) when rollouts carry features, or
//               always from an ONNX encoder (model.rgb_encoder.onnx)
//            -> Policy::Step in blocks of exactly actors.inference_block rows
//               (rows that need no policy this step are computed and
//               ignored; the last block is padded), skipping blocks in
//               which no runner needs the policy
//            -> every runner advances one action (parallel over runners)
//            -> helped members go back to their groups' owners (serially)
//            -> finished runners hand over their rollouts
//   SetWeights(w) between ticks; it never changes a running rollout's policy
//   (the caller only swaps when Idle(), or accepts mixing when it opts in).
//
// Determinism: each runner draws only from its task's Rng streams, and every
// policy call has the same shape (one block) whatever M, so a rollout depends
// only on (task, episode, weights), not on M, the thread count, or which slot
// runs it, or which runner samples which group member
// (tests/actors/actor_core_concurrent_test.cc). A GEMM's rounding depends on its
// shape, which is why the block size is fixed rather than M.
//
// Thread safety: one thread drives an ActorCore; it uses `threads` inside.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "actors/actor_config.h"
#include "actors/episode_runner.h"
#include "env/render/renderer.h"
#include "env/scene_cache.h"
#include "model/onnx_encoder.h"
#include "model/policy.h"
#include "model/threads.h"

namespace budvln::actors {

// The episode a task names: (split, episode id) -> Episode. Throws Error for an
// unknown episode. Must stay valid while the ActorCore lives.
using EpisodeLookup = std::function<const Episode&(const std::string& split, int64_t episode_id)>;

struct ActorCounters {
  RunnerCounters runners;
  uint64_t ticks = 0;
  uint64_t rollouts = 0;
  uint64_t failed_tasks = 0;  // episodes that could not start (bad data)
  double seconds_render = 0, seconds_env = 0, seconds_inference = 0;
};

class ActorCore {
 public:
  // `encoder`: the process's ONNX encoder of model.rgb_encoder.onnx
  // (model::ResolveEncoders), shared by its actors (Encode is thread-safe);
  // null: loaded here when the model has one.
  ActorCore(const ActorConfig& config, const model::ModelConfig& model_config,
            const env::EnvConfig& env_config, const env::RenderConfig& render_config,
            const TriggerConfig& triggers, EpisodeLookup episodes, env::SceneCache* scenes,
            const model::Threads* threads,
            std::shared_ptr<const model::OnnxEncoder> encoder = nullptr);

  int slots() const { return static_cast<int>(runners_.size()); }
  int free_slots() const;
  bool Idle() const { return free_slots() == slots(); }

  // Starts the task on a free runner. Returns false when none is free. A task
  // whose episode cannot be started (unknown episode, off-navmesh start) is
  // answered with an empty kEval rollout in the next Tick() and counted.
  bool Offer(const Task& task);

  // One step of every active runner; appends finished rollouts (stamped with
  // the policy version and `actor_id`) to *out.
  void Tick(std::vector<Rollout>* out);

  // Runs tasks to completion, offering them in order as slots free up.
  // Returns the rollouts in task order.
  std::vector<Rollout> Run(const std::vector<Task>& tasks);

  // Replaces the policy's parameters (model/weights_io.h order). Throws Error
  // when the architecture or size does not match (another model config).
  void SetWeights(const Weights& weights);
  uint64_t weights_version() const { return weights_version_; }
  model::Policy& policy() { return policy_; }

  void set_actor_id(uint64_t id) { actor_id_ = id; }
  const ActorCounters& counters() const;

 private:
  struct Slot {
    std::unique_ptr<EpisodeRunner> runner;
    std::unique_ptr<env::Renderer> renderer;
    const env::LoadedScene* renderer_scene = nullptr;
    std::optional<Rollout> failed;  // answer for a task that could not start
  };
  void EnsureRenderer(Slot* slot);

  ActorConfig config_;
  env::RenderConfig render_config_;
  EpisodeLookup episodes_;
  env::SceneCache* scenes_;
  const model::Threads* threads_;
  model::Policy policy_;
  std::shared_ptr<const model::OnnxEncoder> encoder_;  // model.rgb_encoder.onnx, else null
  int block_ = 1;                                      // rows per policy call
  std::vector<model::Policy::InferenceState> states_;  // one per block
  uint64_t weights_version_ = 0;
  uint64_t actor_id_ = 0;
  std::vector<Slot> slots_;
  std::vector<EpisodeRunner*> runners_;
  // Per-tick buffers, sized once, one frame per row: RGB when the policy
  // sees it (model.inputs), depth as rendered and as rollouts carry it
  // (model::DepthToWire) when it sees depth.
  std::vector<uint8_t> frames_;
  std::vector<float> depth_metres_;
  std::vector<uint16_t> depth_;
  std::vector<float> input_, features_, logits_;
  std::vector<int32_t> actions_;
  mutable ActorCounters counters_;
};

}  // namespace budvln::actors
