// VecEnv: N copies of a VLN-CE environment over one dataset split, stepped
// together in parallel by budvln's own threads, for agents written in Python
// (python/module.cc binds it as budvln.VecEnv) or C++.
//
//   VecEnv env(config, "data/quickstart", "val_unseen", N, threads, seed);
//   env.Reset();                       // every copy starts its first episode
//   loop: write actions -> env.Step()  // every copy acts once, in parallel;
//         read the observation buffers  // finished copies report, then start
//                                       // the split's next episode
//
// Episodes: a seeded permutation of the split, handed out in copy order (at
// Reset, then to each copy whose episode ended, in copy order after every
// step), cycling when exhausted. So the same seed gives the same episodes,
// actions give the same frames, whatever `threads` is.
//
// Observations of copy i, after Reset or Step (buffers owned by the VecEnv,
// overwritten by the next call): rgb [H, W, 3] uint8, depth [H, W] float32
// metres (render.max_depth_m where nothing is hit), the instruction's tokens
// [L] int32 (env.max_instruction_tokens, zero padded) and text, the oracle's
// next action (the shortest path to the goal, as VLN-CE's expert), and the
// episode id. After Step, also: done (the episode ended at this step: STOP or
// the step limit; the observation is then already the next episode's first),
// reward (dense: the decrease of the geodesic distance to the goal, plus
// `success_reward` on a successful STOP; 0 when dense rewards are off), and
// for a done copy the finished episode's VLN-CE metrics.
//
// Thread safety: one thread drives a VecEnv; it uses its own threads inside.
// Errors: a config, dataset or scene that cannot be read throws Error with
// the CLI's one-line message; an episode that cannot start (start off the
// navmesh) is an Error naming it.
#pragma once

#include <tbb/task_arena.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/records.h"
#include "env/dataset.h"
#include "env/env.h"
#include "env/render/renderer.h"
#include "env/scene_cache.h"

namespace budvln::python {

struct VecEnvOptions {
  bool dense_reward = false;
  double success_reward = 2.5;  // habitat's default success bonus
  bool render_depth = true;
  bool oracle_actions = true;
};

class VecEnv {
 public:
  // `config`: the full schema's config (env, navmesh, render sections are
  // used; data.dir is ignored in favour of `dataset`). Throws Error.
  VecEnv(const config::Config& config, const std::string& dataset, const std::string& split,
         int num_envs, int threads, uint64_t seed, VecEnvOptions options = {});
  ~VecEnv();

  int num_envs() const { return static_cast<int>(copies_.size()); }
  int height() const { return render_.height; }
  int width() const { return render_.width; }
  int max_tokens() const { return env_.max_instruction_tokens; }
  const env::Dataset& dataset() const { return dataset_; }

  void Reset();
  // One action per copy (0 STOP, 1 FORWARD, 2 LEFT, 3 RIGHT). Throws Error
  // on a wrong count or an action outside [0, 4).
  void Step(std::span<const int32_t> actions);

  // The observation buffers (see the top of this file), contiguous over copies.
  std::span<const uint8_t> rgb() const { return rgb_; }
  std::span<const float> depth() const { return depth_; }
  std::span<const int32_t> tokens() const { return tokens_; }
  std::span<const uint8_t> done() const { return done_; }
  std::span<const float> reward() const { return reward_; }
  std::span<const int32_t> oracle() const { return oracle_; }
  std::span<const int64_t> episode_ids() const { return episode_ids_; }
  const std::string& instruction(int i) const;
  // The metrics of the episode copy i finished at the last Step (when done()[i]).
  const EpisodeMetrics& finished_metrics(int i) const;
  int64_t finished_episode(int i) const;

 private:
  struct Copy;
  void Start(int i);                // the next episode of the order
  void Observe(int i);              // render + tokens + oracle into the buffers
  void EnsureRenderer(Copy* copy);  // a renderer for the copy's scene

  env::EnvConfig env_;
  env::RenderConfig render_;
  VecEnvOptions options_;
  env::Dataset dataset_;
  std::unique_ptr<env::SceneCache> scenes_;
  std::vector<size_t> order_;  // indices into dataset_.episodes
  size_t next_ = 0;            // position in order_
  std::vector<std::unique_ptr<Copy>> copies_;
  tbb::task_arena arena_;

  std::vector<uint8_t> rgb_;
  std::vector<float> depth_;
  std::vector<int32_t> tokens_, oracle_;
  std::vector<uint8_t> done_;
  std::vector<float> reward_;
  std::vector<int64_t> episode_ids_;
};

}  // namespace budvln::python
