#include "actors/actor_core.h"

#include <algorithm>
#include <map>

#include "core/error.h"
#include "core/log.h"

namespace budvln::actors {

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

ObsKind RecordKind(const std::string& name) {
  if (name == "pixels") return ObsKind::kPixels;
  if (name == "features") return ObsKind::kFeatures;
  Fail("actors.observations: unknown value '{}'", name);
}

// A placeholder instruction for rows with no task (the model needs every row
// initialised before a batched step).
const std::vector<int32_t> kIdleTokens = {1};

}  // namespace

ActorCore::ActorCore(const ActorConfig& config, const model::ModelConfig& model_config,
                     const env::EnvConfig& env_config, const env::RenderConfig& render_config,
                     const TriggerConfig& triggers, EpisodeLookup episodes,
                     env::SceneCache* scenes, const model::Threads* threads)
    : config_(config),
      render_config_(render_config),
      episodes_(std::move(episodes)),
      scenes_(scenes),
      threads_(threads),
      policy_(model_config),
      record_(RecordKind(config.observations)) {
  BUDVLN_CHECK(threads_ != nullptr && scenes_ != nullptr);
  if (render_config.width != model_config.image_width ||
      render_config.height != model_config.image_height) {
    Fail("render.width x render.height ({}x{}) must equal model.image_width x "
         "model.image_height ({}x{})",
         render_config.width, render_config.height, model_config.image_width,
         model_config.image_height);
  }
  const int m = config.envs;
  state_ = policy_.NewState(m);
  for (int i = 0; i < m; ++i) {
    Slot s;
    s.runner = std::make_unique<EpisodeRunner>(env_config, triggers, record_, render_config.height,
                                               render_config.width, policy_.feature_dim());
    runners_.push_back(s.runner.get());
    slots_.push_back(std::move(s));
    policy_.ResetEnv(*threads_, &state_, i, kIdleTokens);
  }
  frames_.assign(size_t(m) * render_config.width * render_config.height * 3, 0);
  input_.assign(size_t(m) * policy_.frame_size(), 0.f);
  features_.assign(size_t(m) * policy_.feature_dim(), 0.f);
  logits_.assign(size_t(m) * kNumActions, 0.f);
  actions_.assign(size_t(m), 0);
}

int ActorCore::free_slots() const {
  int n = 0;
  for (const auto& s : slots_) n += (!s.runner->active() && !s.runner->finished() && !s.failed);
  return n;
}

bool ActorCore::Offer(const Task& task) {
  for (auto& s : slots_) {
    if (s.runner->active() || s.runner->finished() || s.failed) continue;
    try {
      const Episode& ep = episodes_(task.split, task.episode_id);
      s.runner->Begin(task, ep, scenes_->Get(ep.scene_id));
    } catch (const Error& e) {
      spdlog::warn("task {} ({}/{}): {}", task.task_id, task.split, task.episode_id, e.what());
      Rollout r;
      r.task_id = task.task_id;
      r.split = task.split;
      r.episode_id = task.episode_id;
      r.kind = RolloutKind::kEval;
      s.failed = std::move(r);
      ++counters_.failed_tasks;
    }
    return true;
  }
  return false;
}

void ActorCore::EnsureRenderer(Slot* slot) {
  const env::LoadedScene* scene = &slot->runner->scene();
  if (slot->renderer && slot->renderer_scene == scene) return;
  // Hold the LoadedScene through an aliasing pointer to its Scene.
  auto loaded = scenes_->Get(slot->runner->scene_id());
  std::shared_ptr<const env::Scene> as_scene(loaded, &loaded->scene);
  slot->renderer = env::MakeRenderer(render_config_, env::SharedRenderScene(as_scene));
  slot->renderer_scene = scene;
}

void ActorCore::Tick(std::vector<Rollout>* out) {
  const int m = slots();
  const size_t frame_bytes = size_t(render_config_.width) * render_config_.height * 3;
  // Renderers are made on this thread (OSMesa contexts are per thread).
  for (auto& s : slots_) {
    if (s.runner->active()) EnsureRenderer(&s);
  }
  auto t0 = Clock::now();
  threads_->For(m, [&](int64_t i) {
    Slot& s = slots_[size_t(i)];
    if (!s.runner->active()) return;
    s.renderer->Render(s.runner->pose(), std::span<uint8_t>(&frames_[size_t(i) * frame_bytes],
                                                            frame_bytes),
                       {});
  });
  counters_.seconds_render += Since(t0);

  t0 = Clock::now();
  bool any_policy = false, any_active = false;
  for (int i = 0; i < m; ++i) {
    EpisodeRunner* r = runners_[size_t(i)];
    if (!r->active()) continue;
    any_active = true;
    any_policy |= r->wants_policy();
    if (r->policy_reset_pending()) {
      policy_.ResetEnv(*threads_, &state_, i, r->episode().instruction_tokens);
      r->policy_reset_done();
    }
  }
  const bool need_features = record_ == ObsKind::kFeatures && any_active;
  if (any_policy || need_features) {
    for (int i = 0; i < m; ++i) {
      model::PixelsToInput(&frames_[size_t(i) * frame_bytes], render_config_.height,
                           render_config_.width, &input_[size_t(i) * policy_.frame_size()]);
    }
  }
  if (need_features) policy_.EncodeFrames(*threads_, m, input_.data(), features_.data());
  if (any_policy) {
    model::StepObs<float> obs;
    if (record_ == ObsKind::kFeatures) {
      obs.features = features_.data();
    } else {
      obs.pixels = input_.data();
    }
    policy_.Step(*threads_, &state_, obs, logits_.data());
  }
  counters_.seconds_inference += Since(t0);

  t0 = Clock::now();
  threads_->For(m, [&](int64_t i) {
    EpisodeRunner* r = runners_[size_t(i)];
    actions_[size_t(i)] = 0;
    if (!r->active()) return;
    TickInput in;
    in.pixels = &frames_[size_t(i) * frame_bytes];
    if (record_ == ObsKind::kFeatures) in.features = &features_[size_t(i) * policy_.feature_dim()];
    if (r->wants_policy()) in.logits = &logits_[size_t(i) * kNumActions];
    actions_[size_t(i)] = static_cast<int32_t>(r->Advance(in));
  });
  if (any_policy) policy_.RecordActions(&state_, actions_);
  counters_.seconds_env += Since(t0);
  ++counters_.ticks;

  for (auto& s : slots_) {
    std::optional<Rollout> r;
    if (s.failed) {
      r = std::move(*s.failed);
      s.failed.reset();
    } else if (s.runner->finished()) {
      r = s.runner->TakeRollout();
    }
    if (!r) continue;
    r->policy_version = weights_version_;
    r->actor_run_id = actor_run_id_;
    ++counters_.rollouts;
    out->push_back(std::move(*r));
  }
}

std::vector<Rollout> ActorCore::Run(const std::vector<Task>& tasks) {
  std::map<uint64_t, size_t> order;
  for (size_t i = 0; i < tasks.size(); ++i) order[tasks[i].task_id] = i;
  std::vector<Rollout> done(tasks.size());
  size_t next = 0, finished = 0;
  std::vector<Rollout> out;
  while (finished < tasks.size()) {
    while (next < tasks.size() && Offer(tasks[next])) ++next;
    out.clear();
    Tick(&out);
    for (auto& r : out) {
      done[order.at(r.task_id)] = std::move(r);
      ++finished;
    }
  }
  return done;
}

void ActorCore::SetWeights(const Weights& w) {
  auto& params = policy_.params();
  if (w.architecture_hash != params.LayoutHash()) {
    Fail("weights version {}: architecture {:016x} does not match this actor's model {:016x} "
         "(same model.* config on learner and actors?)",
         w.version, w.architecture_hash, params.LayoutHash());
  }
  if (w.parameters.size() != static_cast<size_t>(params.size())) {
    Fail("weights version {}: {} parameters, the model has {}", w.version, w.parameters.size(),
         params.size());
  }
  std::copy(w.parameters.begin(), w.parameters.end(), params.values().begin());
  weights_version_ = w.version;
}

const ActorCounters& ActorCore::counters() const {
  counters_.runners = RunnerCounters{};
  for (const auto* r : runners_) {
    const RunnerCounters& c = r->counters();
    auto& a = counters_.runners;
    a.env_steps += c.env_steps;
    a.oracle_steps += c.oracle_steps;
    a.episodes += c.episodes;
    a.groups += c.groups;
    a.rectifications += c.rectifications;
    a.nothing_to_train += c.nothing_to_train;
    a.anchor_fallbacks += c.anchor_fallbacks;
    for (int k = 0; k < kNumEndReasons; ++k) a.probe_ends[k] += c.probe_ends[k];
  }
  return counters_;
}

}  // namespace budvln::actors
