#include "apps/local_actors.h"

#include <random>

#include "actors/probe_monitor.h"
#include "core/log.h"
#include "env/render/render_config.h"
#include "model/model_config.h"
#include "model/onnx_encoder.h"

namespace budvln::apps {

LocalActors::LocalActors(const config::Config& config,
                         const std::map<std::string, env::Dataset>* datasets,
                         const transport::TransportConfig& transport, const RunId& run)
    : config_(config), datasets_(datasets), transport_(transport), run_(run) {
  const auto env_config = env::EnvConfigSection().Read(config);
  scenes_ = std::make_unique<env::SceneCache>(env_config.scenes_dir,
                                              env::NavMeshConfigSection().Read(config),
                                              env::SceneFrameOf(env_config.scene_frame));
  // Actor ids tell the run's actors apart: fresh every start.
  next_seed_ = std::random_device{}();
}

LocalActors::~LocalActors() { Stop(); }

void LocalActors::Stop() {
  for (auto& a : actors_) a.loop->Stop();
  for (auto& a : actors_) {
    if (a.thread.joinable()) a.thread.join();
  }
  actors_.clear();
}

void LocalActors::Start() {
  Stop();
  const auto actor_config = actors::ActorConfigSection().Read(config_);
  std::shared_ptr<const model::OnnxEncoder> encoder;  // read once, shared by the actors
  const auto model_config = model::ReadModelConfig(config_, &encoder);
  const auto env_config = env::EnvConfigSection().Read(config_);
  const auto render_config = env::RenderConfigSection().Read(config_);
  const auto triggers = actors::TriggerConfigSection().Read(config_);
  actors::EpisodeLookup lookup = [this](const std::string& split, int64_t id) -> const Episode& {
    auto it = datasets_->find(split);
    if (it == datasets_->end()) Fail("no split '{}' loaded", split);
    const Episode* e = it->second.Find(id);
    if (e == nullptr) Fail("split '{}' has no episode {}", split, id);
    return *e;
  };
  actors_.resize(static_cast<size_t>(actor_config.in_process));
  for (size_t i = 0; i < actors_.size(); ++i) {
    Actor& a = actors_[i];
    a.transport = transport::Transport::Create(transport_, "actor");
    a.threads = std::make_unique<model::Threads>(actor_config.threads);
    a.core = std::make_unique<actors::ActorCore>(actor_config, model_config, env_config,
                                                 render_config, triggers, lookup, scenes_.get(),
                                                 a.threads.get(), encoder);
    std::mt19937_64 gen(next_seed_++);
    a.loop = std::make_unique<actors::ActorLoop>(actor_config, a.core.get(), a.transport.get(),
                                                 gen() | 1, run_);
    a.thread = std::thread([loop = a.loop.get()] {
      try {
        loop->Run();
      } catch (const Error& e) {
        spdlog::error("actor stopped: {}", e.what());
      }
    });
  }
}

}  // namespace budvln::apps
