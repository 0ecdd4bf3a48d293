#include "python/vec_env.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "core/rng.h"
#include "env/oracle.h"
#include "env/render/render_config.h"

namespace budvln::python {

struct VecEnv::Copy {
  std::shared_ptr<const env::LoadedScene> scene;
  std::unique_ptr<env::Env> env;
  std::unique_ptr<env::Renderer> renderer;
  const env::LoadedScene* renderer_scene = nullptr;
  const Episode* episode = nullptr;
  double distance = 0;  // to the goal, before the next action
  EpisodeMetrics finished;
  int64_t finished_id = -1;
};

VecEnv::VecEnv(const config::Config& config, const std::string& dataset, const std::string& split,
               int num_envs, int threads, uint64_t seed, VecEnvOptions options)
    : env_(env::EnvConfigSection().Read(config)),
      render_(env::RenderConfigSection().Read(config)),
      options_(options),
      dataset_(env::ReadDataset(dataset, split)),
      arena_(std::max(1, threads)) {
  if (num_envs < 1) Fail("VecEnv: num_envs must be at least 1 (got {})", num_envs);
  if (threads < 1) Fail("VecEnv: threads must be at least 1 (got {})", threads);
  if (dataset_.episodes.empty()) Fail("{}: split '{}' has no episodes", dataset, split);
  scenes_ = std::make_unique<env::SceneCache>(env::ScenesDirOf(dataset, env_.scenes_dir),
                                              env::NavMeshConfigSection().Read(config),
                                              env::SceneFrameOf(env_.scene_frame));
  order_.resize(dataset_.episodes.size());
  std::iota(order_.begin(), order_.end(), size_t{0});
  Rng rng = Rng::Stream(seed, "vec env episode order");
  for (size_t i = order_.size(); i > 1; --i) {
    std::swap(order_[i - 1], order_[static_cast<size_t>(rng.UniformInt(i))]);
  }
  const size_t n = static_cast<size_t>(num_envs);
  for (size_t i = 0; i < n; ++i) copies_.push_back(std::make_unique<Copy>());
  rgb_.assign(n * render_.height * render_.width * 3, 0);
  depth_.assign(options_.render_depth ? n * render_.height * render_.width : 0, 0.f);
  tokens_.assign(n * env_.max_instruction_tokens, 0);
  oracle_.assign(n, 0);
  done_.assign(n, 0);
  reward_.assign(n, 0.f);
  episode_ids_.assign(n, 0);
}

VecEnv::~VecEnv() = default;

void VecEnv::Start(int i) {
  Copy& c = *copies_[i];
  const Episode& e = dataset_.episodes[order_[next_ % order_.size()]];
  ++next_;
  auto scene = scenes_->Get(e.scene_id);
  if (c.scene != scene) {
    c.env = std::make_unique<env::Env>(scene->navmesh, env_);
    c.scene = std::move(scene);
  }
  c.env->Reset(e);
  c.episode = &e;
  c.distance = c.env->distance_to_goal();
  episode_ids_[i] = e.episode_id;
}

void VecEnv::EnsureRenderer(Copy* c) {
  if (c->renderer && c->renderer_scene == c->scene.get()) return;
  // Hold the LoadedScene through an aliasing pointer to its Scene.
  std::shared_ptr<const env::Scene> as_scene(c->scene, &c->scene->scene);
  c->renderer = env::MakeRenderer(render_, env::SharedRenderScene(as_scene));
  c->renderer_scene = c->scene.get();
}

void VecEnv::Observe(int i) {
  Copy& c = *copies_[i];
  const size_t rgb_size = size_t(render_.height) * render_.width * 3;
  const size_t depth_size = size_t(render_.height) * render_.width;
  c.renderer->Render(c.env->PoseRecord(), std::span<uint8_t>(rgb_).subspan(i * rgb_size, rgb_size),
                     options_.render_depth
                         ? std::span<float>(depth_).subspan(i * depth_size, depth_size)
                         : std::span<float>());
  const size_t L = static_cast<size_t>(env_.max_instruction_tokens);
  const auto& words = c.episode->instruction_tokens;
  int32_t* out = tokens_.data() + i * L;
  const size_t n = std::min(L, words.size());
  std::copy_n(words.begin(), n, out);
  std::fill(out + n, out + L, 0);
  oracle_[i] = options_.oracle_actions ? static_cast<int32_t>(env::OracleAction(c.env.get())) : 0;
}

void VecEnv::Reset() {
  next_ = 0;
  for (int i = 0; i < num_envs(); ++i) {
    Start(i);
    EnsureRenderer(copies_[i].get());
  }
  arena_.execute([&] { tbb::parallel_for(0, num_envs(), [&](int i) { Observe(i); }); });
  std::fill(done_.begin(), done_.end(), 0);
  std::fill(reward_.begin(), reward_.end(), 0.f);
}

void VecEnv::Step(std::span<const int32_t> actions) {
  if (actions.size() != copies_.size()) {
    Fail("VecEnv.step: {} actions for {} envs", actions.size(), copies_.size());
  }
  for (size_t i = 0; i < actions.size(); ++i) {
    if (actions[i] < 0 || actions[i] >= kNumActions) {
      Fail("VecEnv.step: actions[{}] is {}, not an action (0 STOP, 1 FORWARD, 2 LEFT, 3 RIGHT)", i,
           actions[i]);
    }
  }
  arena_.execute([&] {
    tbb::parallel_for(0, num_envs(), [&](int i) {
      Copy& c = *copies_[i];
      const env::StepResult r = c.env->Step(static_cast<Action>(actions[i]));
      float reward = 0.f;
      if (options_.dense_reward) {
        reward = static_cast<float>(c.distance - r.distance_to_goal);
        if (r.done && c.env->Metrics().success > 0)
          reward += static_cast<float>(options_.success_reward);
      }
      c.distance = r.distance_to_goal;
      reward_[i] = reward;
      done_[i] = r.done ? 1 : 0;
      if (r.done) {
        c.finished = c.env->Metrics();
        c.finished_id = c.episode->episode_id;
      } else {
        Observe(i);
      }
    });
  });
  // Finished copies start the next episodes in copy order (deterministic),
  // then are observed in parallel.
  std::vector<int> restarted;
  for (int i = 0; i < num_envs(); ++i) {
    if (!done_[i]) continue;
    Start(i);
    EnsureRenderer(copies_[i].get());
    restarted.push_back(i);
  }
  if (restarted.empty()) return;
  arena_.execute([&] {
    tbb::parallel_for(size_t{0}, restarted.size(), [&](size_t k) { Observe(restarted[k]); });
  });
}

const std::string& VecEnv::instruction(int i) const {
  BUDVLN_CHECK(i >= 0 && i < num_envs());
  return copies_[i]->episode->instruction_text;
}

const EpisodeMetrics& VecEnv::finished_metrics(int i) const {
  BUDVLN_CHECK(i >= 0 && i < num_envs());
  return copies_[i]->finished;
}

int64_t VecEnv::finished_episode(int i) const {
  BUDVLN_CHECK(i >= 0 && i < num_envs());
  return copies_[i]->finished_id;
}

}  // namespace budvln::python
