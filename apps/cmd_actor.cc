// `budvln actor --config X [--envs M] [--threads T]`: one actor process. It
// joins the learner's domain (transport.*), binds to one run (actors.join:
// a run name or id; empty: the first learner it hears), announces itself
// with a fresh random actor id, heartbeats, and serves the tasks of that
// run addressed to it until the run's learner says stop or Ctrl-C. It never
// switches runs: other runs on the domain are logged once and ignored, and
// only a restarted learner of the same run (--resume) rebinds it. Start any
// number of them, on any host that reaches the learner, before or after it.
//
// The datasets and scenes are read from data.dir / env.scenes_dir when a task
// first names a split, so an actor can start before the learner has
// generated the data; on another host they must be the same files (a shared
// directory, or `budvln generate` with the same preset and seed, which is
// byte-identical).
#include <tbb/global_control.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "actors/actor_config.h"
#include "actors/actor_core.h"
#include "actors/actor_loop.h"
#include "actors/probe_monitor.h"
#include "apps/cli.h"
#include "apps/signals.h"
#include "core/log.h"
#include "core/run_dir.h"
#include "core/run_id.h"
#include "env/dataset.h"
#include "env/render/render_config.h"
#include "env/scene_cache.h"
#include "learner/session.h"
#include "model/model_config.h"
#include "model/onnx_encoder.h"
#include "transport/transport.h"

namespace budvln::apps {

namespace {

struct ActorArgs {
  ConfigArgs config;
  int envs = 0;     // 0: actors.envs
  int threads = 0;  // 0: actors.threads
};

// The run this actor serves: the one actors.join names, by id (no need to
// hear it first) or by name, else the first learner heard on the domain.
// A learner is heard through its control messages (transient-local, so one
// that started earlier is heard at once); a run whose last word was stop is
// passed over. The reader that heard the learner and what it heard go to
// the actor's loop (ActorLoop::Joined), so that a stop written right after
// is not missed. Throws ExitStatus 130 on Ctrl-C and Error after
// actors.join_wait_seconds without a learner of the run.
RunId FindRun(transport::Transport& transport, const actors::ActorConfig& c,
              const std::atomic<bool>& stop, actors::ActorLoop::Joined* joined) {
  if (const auto id = RunId::Parse(c.join)) {
    spdlog::info("actor: serving run {} (actors.join)", id->Hex());
    return *id;
  }
  auto control = transport.MakeReader<Control>(RunId{});  // every run's
  const auto started = std::chrono::steady_clock::now();
  const auto wait = std::chrono::duration<double>(c.join_wait_seconds);
  std::set<RunId> passed;
  Control msg;
  while (!stop.load()) {
    // Checked on every pass: other runs' control messages must not keep an
    // actor waiting past its bound.
    if (c.join_wait_seconds > 0 && std::chrono::steady_clock::now() - started > wait) {
      Fail("actors.join: no learner of {} heard in {} s (is it running on this domain?)",
           c.join.empty() ? std::string("any run") : "run '" + c.join + "'", c.join_wait_seconds);
    }
    if (control->Take(&msg, std::chrono::milliseconds(100)) != transport::ReadResult::kOk) continue;
    const RunId run = control->last_run();
    const bool named = c.join.empty() || msg.run_name == c.join;
    if (named && msg.command != ControlCommand::kStop) {
      spdlog::info("actor: serving run {} (id {}) of learner {}", msg.run_name, run.Hex(),
                   msg.learner);
      joined->control = std::move(control);
      joined->heard = msg;
      return run;
    }
    if (passed.insert(run).second) {
      spdlog::info("actor: ignoring run {} (id {}) on the domain: {}", msg.run_name, run.Hex(),
                   named ? "its learner has stopped" : "actors.join names '" + c.join + "'");
    }
  }
  throw ExitStatus{130};
}

void RunActor(const ActorArgs& a) {
  const config::Config cfg = LoadConfig(a.config);
  InitLogging(RunConfigSection().Read(cfg).log_level);
  auto actor_config = actors::ActorConfigSection().Read(cfg);
  if (a.envs > 0) actor_config.envs = a.envs;
  if (a.threads > 0) actor_config.threads = a.threads;
  const auto data = learner::DataConfigSection().Read(cfg);
  const auto env_config = env::EnvConfigSection().Read(cfg);
  const auto transport_config = transport::TransportConfigFor(cfg, "actor");

  // Splits, read on first use. Only the actor's thread looks episodes up.
  std::map<std::string, env::Dataset> datasets;
  actors::EpisodeLookup lookup = [&](const std::string& split, int64_t id) -> const Episode& {
    auto it = datasets.find(split);
    if (it == datasets.end()) it = datasets.emplace(split, env::ReadDataset(data.dir, split)).first;
    const Episode* e = it->second.Find(id);
    if (e == nullptr) Fail("{}: split '{}' has no episode {}", data.dir, split, id);
    return *e;
  };
  env::SceneCache scenes(env_config.scenes_dir, env::NavMeshConfigSection().Read(cfg),
                         env::SceneFrameOf(env_config.scene_frame));
  const std::atomic<bool>& stop = InstallStopSignals();
  auto transport =
      transport::Transport::Create(transport_config, fmt::format("actor pid {}", ::getpid()));
  // --threads is the process's whole oneTBB budget. Without this cap the
  // first Embree scene build starts a worker per core, which later spins
  // (sched_yield) next to the actor: measured with 8 actor processes on 2
  // cores, where those spinners took CPU from the actors themselves.
  tbb::global_control tbb_budget(tbb::global_control::max_allowed_parallelism,
                                 static_cast<size_t>(actor_config.threads));
  model::Threads threads(actor_config.threads);
  std::shared_ptr<const model::OnnxEncoder> encoder;
  const model::ModelConfig model_config = model::ReadModelConfig(cfg, &encoder);
  actors::ActorCore core(
      actor_config, model_config, env_config, env::RenderConfigSection().Read(cfg),
      actors::TriggerConfigSection().Read(cfg), lookup, &scenes, &threads, std::move(encoder));
  actors::ActorLoop::Joined joined;
  const RunId run = FindRun(*transport, actor_config, stop, &joined);
  const uint64_t actor_id = std::random_device{}() * 0x9e3779b97f4a7c15ull ^ std::random_device{}();
  actors::ActorLoop loop(actor_config, &core, transport.get(), actor_id | 1, run,
                         std::move(joined));
  spdlog::info("actor {:016x} (pid {}) of run {}: {} envs, {} threads, {} transport on domain {}",
               loop.actor_id(), ::getpid(), run.Short(), actor_config.envs, actor_config.threads,
               transport_config.backend, transport_config.domain_id);

  std::atomic<bool> done{false};
  std::thread watcher([&] {
    while (!done.load()) {
      if (stop.load()) {
        loop.Stop();
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  uint64_t sent = 0;
  try {
    sent = loop.Run();
  } catch (...) {
    done.store(true);
    watcher.join();
    throw;
  }
  done.store(true);
  watcher.join();
  spdlog::info("actor {:016x} leaves after {} rollouts", loop.actor_id(), sent);
  if (stop.load()) throw ExitStatus{130};
}

}  // namespace

void RegisterActorCommand(CLI::App* app) {
  static ActorArgs args;
  auto* cmd = app->add_subcommand(
      "actor", "One actor process: joins the learner's domain and rolls out the tasks it is given");
  AddConfigOptions(cmd, &args.config);
  cmd->add_option("--envs", args.envs, "Env copies stepped together (default actors.envs)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--threads", args.threads,
                  "Threads of this actor process, its whole oneTBB pool (default actors.threads)")
      ->check(CLI::Range(1, 256));
  cmd->callback([] { RunActor(args); });
}

}  // namespace budvln::apps
