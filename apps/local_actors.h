// LocalActors: N actors as threads of this process, each with its own
// transport participant (the in-memory twin, or DDS with actors.external),
// sharing one SceneCache and the datasets (both immutable once loaded).
// They are bound to the learner's run when they are made, for good.
//
// Start() launches them (each with a fresh random actor id); Stop() and the
// destructor stop and join them (shutdown order: Stop() every loop, join,
// destroy loops and cores, then the transports). They serve every phase as
// they are: tasks say what to record.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "actors/actor_core.h"
#include "actors/actor_loop.h"
#include "core/config.h"
#include "env/dataset.h"
#include "env/scene_cache.h"
#include "model/threads.h"
#include "transport/transport.h"

namespace budvln::apps {

class LocalActors {
 public:
  // `datasets`: split -> dataset, read-only while actors run; `transport`:
  // how they reach the learner; `run`: the learner's run.
  LocalActors(const config::Config& config, const std::map<std::string, env::Dataset>* datasets,
              const transport::TransportConfig& transport, const RunId& run);
  ~LocalActors();

  void Start();
  void Stop();

 private:
  struct Actor {
    std::unique_ptr<transport::Transport> transport;
    std::unique_ptr<model::Threads> threads;
    std::unique_ptr<actors::ActorCore> core;
    std::unique_ptr<actors::ActorLoop> loop;
    std::thread thread;
  };

  const config::Config& config_;
  const std::map<std::string, env::Dataset>* datasets_;
  transport::TransportConfig transport_;
  RunId run_;
  std::unique_ptr<env::SceneCache> scenes_;
  std::vector<Actor> actors_;
  uint64_t next_seed_;
};

}  // namespace budvln::apps
