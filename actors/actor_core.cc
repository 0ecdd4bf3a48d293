#include "actors/actor_core.h"

#include <algorithm>
#include <map>
#include <type_traits>

#include "core/error.h"
#include "core/log.h"
#include "env/vocab.h"
#include "model/weights_io.h"

namespace budvln::actors {

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A placeholder instruction for rows with no task (the model needs every row
// initialised before a batched step).
const std::vector<int32_t> kIdleTokens = {1};

// The frame of a vision-blind task (Blind::kVision): uniform mid grey, and
// depth half the range everywhere.
constexpr uint8_t kBlindGrey = 128;
constexpr uint16_t kBlindDepth = 32768;

}  // namespace

ActorCore::ActorCore(const ActorConfig& config, const model::ModelConfig& model_config,
                     const env::EnvConfig& env_config, const env::RenderConfig& render_config,
                     const TriggerConfig& triggers, EpisodeLookup episodes, env::SceneCache* scenes,
                     const model::Threads* threads,
                     std::shared_ptr<const model::OnnxEncoder> encoder)
    : config_(config),
      render_config_(render_config),
      episodes_(std::move(episodes)),
      scenes_(scenes),
      threads_(threads),
      policy_(model_config) {
  BUDVLN_CHECK(threads_ != nullptr && scenes_ != nullptr);
  if (render_config.width != model_config.image_width ||
      render_config.height != model_config.image_height) {
    Fail(
        "render.width x render.height ({}x{}) must equal model.image_width x "
        "model.image_height ({}x{})",
        render_config.width, render_config.height, model_config.image_width,
        model_config.image_height);
  }
  if (policy_.external_encoder()) {
    encoder_ = encoder ? std::move(encoder)
                       : std::make_shared<const model::OnnxEncoder>(
                             model::RgbEncoderSpec(model_config), render_config.height,
                             render_config.width);
    if (encoder_->hash() != model_config.encoder_hash) {
      Fail("{}: the encoder file changed while the run started", model_config.rgb_encoder_onnx);
    }
  }
  const int m = config.envs;
  block_ = config.inference_block;
  const int blocks = (m + block_ - 1) / block_;
  for (int b = 0; b < blocks; ++b) {
    states_.push_back(policy_.NewState(block_));
    for (int r = 0; r < block_; ++r) policy_.ResetEnv(*threads_, &states_.back(), r, kIdleTokens);
  }
  for (int i = 0; i < m; ++i) {
    Slot s;
    s.runner = std::make_unique<EpisodeRunner>(env_config, triggers, render_config.height,
                                               render_config.width, policy_.feature_dim());
    runners_.push_back(s.runner.get());
    slots_.push_back(std::move(s));
  }
  // Per-row buffers cover whole blocks; padding rows stay zero.
  const size_t rows = size_t(blocks) * block_;
  const size_t plane = size_t(render_config.width) * render_config.height;
  if (model_config.uses_rgb()) frames_.assign(rows * plane * 3, 0);
  if (model_config.uses_depth()) {
    depth_metres_.assign(rows * plane, 0.f);
    depth_.assign(rows * plane, 0);
  }
  if (!encoder_) input_.assign(rows * policy_.frame_size(), 0.f);
  features_.assign(rows * policy_.feature_dim(), 0.f);
  logits_.assign(rows * kNumActions, 0.f);
  actions_.assign(rows, 0);
}

int ActorCore::free_slots() const {
  int n = 0;
  for (const auto& s : slots_) n += (!s.runner->occupied() && !s.failed);
  return n;
}

bool ActorCore::Offer(const Task& task) {
  for (auto& s : slots_) {
    if (s.runner->occupied() || s.failed) continue;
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
  const size_t plane = size_t(render_config_.width) * render_config_.height;
  const size_t frame_bytes = plane * 3;
  const bool rgb = policy_.config().uses_rgb(), depth = policy_.config().uses_depth();
  const auto rgb_of = [&](int64_t row) {
    return rgb ? &frames_[size_t(row) * frame_bytes] : nullptr;
  };
  const auto depth_of = [&](int64_t row) { return depth ? &depth_[size_t(row) * plane] : nullptr; };
  if (config_.help_groups) {
    // Free copies take the members nobody has started yet, in slot order.
    size_t owner = 0;
    for (auto& s : slots_) {
      if (s.runner->occupied() || s.failed) continue;
      while (owner < slots_.size() && slots_[owner].runner->unclaimed_members() == 0) ++owner;
      if (owner == slots_.size()) break;
      s.runner->BeginHelper(slots_[owner].runner.get());
    }
  }
  // Renderers are made on this thread (OSMesa contexts are per thread).
  for (auto& s : slots_) {
    if (s.runner->active()) EnsureRenderer(&s);
  }
  auto t0 = Clock::now();
  threads_->For(m, [&](int64_t i) {
    Slot& s = slots_[size_t(i)];
    if (!s.runner->active()) return;
    // Only what the policy sees is rendered.
    const std::span<uint8_t> frame(rgb_of(i), rgb ? frame_bytes : 0);
    const std::span<float> metres(depth ? &depth_metres_[size_t(i) * plane] : nullptr,
                                  depth ? plane : 0);
    if (s.runner->task().blind == Blind::kVision) {
      std::fill(frame.begin(), frame.end(), kBlindGrey);  // nothing to see
      if (depth) std::fill_n(depth_of(i), plane, kBlindDepth);
    } else {
      s.renderer->Render(s.runner->pose(), frame, metres);
      if (depth) model::DepthToWire(metres, render_config_.max_depth_m, depth_of(i));
    }
  });
  counters_.seconds_render += Since(t0);

  t0 = Clock::now();
  const int blocks = static_cast<int>(states_.size());
  std::vector<uint8_t> block_policy(size_t(blocks), 0), block_features(size_t(blocks), 0);
  for (int i = 0; i < m; ++i) {
    EpisodeRunner* r = runners_[size_t(i)];
    if (!r->active()) continue;
    block_features[size_t(i / block_)] |= r->records_features();
    block_policy[size_t(i / block_)] |= r->wants_policy();
    if (r->policy_reset_pending()) {
      const std::vector<int32_t>& tokens = r->episode().instruction_tokens;
      if (r->task().blind == Blind::kInstruction) {
        policy_.ResetEnv(*threads_, &states_[size_t(i / block_)], i % block_,
                         env::HideWords(tokens));
      } else {
        policy_.ResetEnv(*threads_, &states_[size_t(i / block_)], i % block_, tokens);
      }
      r->policy_reset_done();
    }
  }
  const int64_t fsize = policy_.frame_size(), fdim = policy_.feature_dim();
  for (int b = 0; b < blocks; ++b) {
    const bool need_features = block_features[size_t(b)];
    if (!block_policy[size_t(b)] && !need_features) continue;
    const int64_t row0 = int64_t{b} * block_;
    if (encoder_) {
      // An ONNX encoder's features are the policy's only input.
      encoder_->Encode(*threads_, block_, rgb_of(row0), &features_[size_t(row0 * fdim)]);
    } else {
      for (int64_t i = row0; i < row0 + block_; ++i) {
        model::FrameToInput(rgb_of(i), depth_of(i), render_config_.height, render_config_.width,
                            &input_[size_t(i * fsize)]);
      }
      if (need_features) {
        // In the scratch of the block's state, which its Step uses next.
        policy_.EncodeFrames(*threads_, &states_[size_t(b)].ws, block_,
                             &input_[size_t(row0 * fsize)], &features_[size_t(row0 * fdim)]);
      }
    }
    if (block_policy[size_t(b)]) {
      model::StepObs<float> obs;
      // Encoding first and stepping from the features is the same arithmetic
      // as stepping from pixels (same functions, same shapes): bitwise equal.
      if (need_features || encoder_) {
        obs.features = &features_[size_t(row0 * fdim)];
      } else {
        obs.pixels = &input_[size_t(row0 * fsize)];
      }
      policy_.Step(*threads_, &states_[size_t(b)], obs, &logits_[size_t(row0) * kNumActions]);
    }
  }
  counters_.seconds_inference += Since(t0);

  t0 = Clock::now();
  threads_->For(m, [&](int64_t i) {
    EpisodeRunner* r = runners_[size_t(i)];
    actions_[size_t(i)] = 0;
    if (!r->active()) return;
    TickInput in;
    in.pixels = rgb_of(i);
    in.depth = depth_of(i);
    if (r->records_features()) in.features = &features_[size_t(i) * policy_.feature_dim()];
    if (r->wants_policy()) in.logits = &logits_[size_t(i) * kNumActions];
    actions_[size_t(i)] = static_cast<int32_t>(r->Advance(in));
  });
  for (int b = 0; b < blocks; ++b) {
    if (!block_policy[size_t(b)]) continue;
    policy_.RecordActions(&states_[size_t(b)],
                          std::span<const int32_t>(actions_).subspan(size_t(b) * block_, block_));
  }
  // Helped members go to their owners (serially: two runners each).
  for (EpisodeRunner* r : runners_) r->HandOver();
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
    r->actor_id = actor_id_;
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
  if (w.architecture_hash != params.ArchHash()) {
    Fail(
        "weights version {}: architecture {:016x} does not match this actor's model {:016x} "
        "(same model.* config on learner and actors?)",
        w.version, w.architecture_hash, params.ArchHash());
  }
  model::UnpackCanonical(w.parameters, &params);
  weights_version_ = w.version;
}

const ActorCounters& ActorCore::counters() const {
  counters_.runners = RunnerCounters{};
  for (const auto* r : runners_) {
    ForEachField(
        [](const Field&, auto& total, const auto& c) {
          if constexpr (std::is_arithmetic_v<std::remove_cvref_t<decltype(c)>>) {
            total += c;
          } else {
            for (size_t k = 0; k < c.size(); ++k) total[k] += c[k];
          }
        },
        counters_.runners, r->counters());
  }
  return counters_;
}

}  // namespace budvln::actors
