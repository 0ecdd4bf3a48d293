// `budvln pretrain`, `budvln train` and `budvln eval`: the learner with N
// actor threads in one process, meeting over the configured transport (DDS
// or the in-memory twin).
//
//   train:    [generate data.dir if missing] -> pretrain (IL) -> eval ->
//             fine-tune (learner.method) -> eval -> table + curves
//   pretrain: [generate] -> pretrain -> eval
//   eval:     --checkpoint C --split S
//   learner:  train without actor threads: actor processes join over DDS
//
// The run's identity (core/run_id.h) comes from its directory: a new run
// gets a new id, --resume keeps it. The in-process actors are bound to it
// when they are made; with actors.external false (the default) they and the
// learner meet over the in-memory transport, private to this process, so a
// one-process run needs no network and no other run can reach it.
//
// Ctrl-C (or SIGTERM): the learner commits a checkpoint of the last finished
// update, tells the actors to stop, and exits with 130; `--resume` continues.
#include <tbb/global_control.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "actors/actor_config.h"
#include "apps/cli.h"
#include "apps/curves.h"
#include "apps/eval_report.h"
#include "apps/local_actors.h"
#include "apps/signals.h"
#include "core/host.h"
#include "core/log.h"
#include "core/run_dir.h"
#include "gen/gen_config.h"
#include "gen/generate.h"
#include "learner/session.h"

namespace budvln::apps {

namespace {

struct TrainArgs {
  ConfigArgs config;
  bool overwrite = false;
  bool resume = false;
  std::string checkpoint;  // eval
  std::string split;       // eval
};

enum class Job { kTrain, kPretrain, kEval, kLearner };

void EnsureDataset(const config::Config& cfg, const learner::DataConfig& data) {
  if (std::filesystem::exists(env::EpisodesPath(data.dir, "train"))) return;
  if (data.generate_preset.empty()) {
    Fail("data.dir '{}' has no train split (generate one with 'budvln generate')", data.dir);
  }
  std::fprintf(stderr, "data: generating preset '%s' into %s\n", data.generate_preset.c_str(),
               data.dir.c_str());
  env::gen::GenerateOptions o;
  o.sizes = env::gen::ReadPreset(cfg, data.generate_preset);
  o.seed = RunConfigSection().Read(cfg).seed;
  o.gen = env::gen::GenConfigSection().Read(cfg);
  o.env = env::EnvConfigSection().Read(cfg);
  o.navmesh = env::NavMeshConfigSection().Read(cfg);
  o.out_dir = data.dir;
  env::gen::GenerateDataset(o, {});
}

// An evaluation of the run read back from its per-episode file (a resumed
// run's earlier evaluations included), or why it could not be.
struct ReadBack {
  const learner::EvalSummary* row;
  std::vector<env::EvaluatedEpisode> episodes;
  std::string error;  // empty: read
};

std::vector<ReadBack> ReadEvaluations(const RunDir& run,
                                      const std::vector<learner::EvalSummary>& rows) {
  std::vector<ReadBack> out;
  for (const auto& r : rows) {
    ReadBack& b = out.emplace_back(ReadBack{&r, {}, {}});
    try {
      b.episodes = env::ReadEvaluation(run.File(learner::EvalFileName(r.tag, r.split)).string());
    } catch (const Error& e) {
      b.error = e.what();
    }
  }
  return out;
}

// The evaluations as a table with 95% intervals. A file an older budvln
// wrote (no reference paths) gives the stored means without intervals.
void PrintTable(const std::vector<ReadBack>& evaluations) {
  std::vector<EvalRow> table;
  std::string notes;
  for (const ReadBack& b : evaluations) {
    const learner::EvalSummary& r = *b.row;
    if (b.error.empty()) {
      table.push_back({r.tag, r.split, env::Summarize(b.episodes, {})});
      continue;
    }
    EvalRow row{r.tag, r.split, {}};
    row.summary.episodes = r.mean.episodes;
    for (int m = 0; m < env::kNumReportedMetrics; ++m) {
      const double v = r.mean.*env::kReportedMetrics[m].mean;
      row.summary.metrics[m] = {v, v, v};
    }
    table.push_back(row);
    notes += fmt::format("no interval for {} on {}: {}\n", r.tag, r.split, b.error);
  }
  std::printf("\n%s%s", FormatTable(table).c_str(), notes.c_str());
}

// The fine-tuned policy against the pretrained one on each evaluated split,
// paired by episode.
void PrintFineTuningGain(const std::vector<ReadBack>& evaluations, const std::string& method) {
  for (const ReadBack& before : evaluations) {
    if (before.row->tag != "pretrained") continue;
    for (const ReadBack& after : evaluations) {
      if (after.row->tag != method || after.row->split != before.row->split) continue;
      const std::string& split = before.row->split;
      std::string error = !before.error.empty() ? before.error : after.error;
      if (error.empty()) {
        try {
          const env::Comparison c = env::ComparePaired(before.episodes, after.episodes, {});
          std::printf("\n%s", FormatComparison("pretrained", method, split, c).c_str());
          continue;
        } catch (const Error& e) {
          error = e.what();
        }
      }
      std::printf("\nno paired difference on %s: %s\n", split.c_str(), error.c_str());
    }
  }
}

// The stages of a job, after the run directory, transport and actors are up.
void RunJobs(Job job, const TrainArgs& a, const config::Config& cfg,
             const learner::DataConfig& data, learner::TrainingSession& session, RunDir& run,
             learner::LearnerLoop& loop, LocalActors& actors) {
  if (a.resume && !session.Resume()) {
    spdlog::info("nothing committed in {} yet: starting from the beginning", run.path().string());
    run.RewindMetrics(0);
  }
  std::vector<learner::EvalSummary> table;
  if (job == Job::kEval) {
    if (a.checkpoint.empty()) Fail("eval needs --checkpoint");
    session.LoadWeights(a.checkpoint);
    const Blind blind = session.EvalBlind();
    table.push_back(session.Evaluate(
        a.split, blind == Blind::kNone ? "checkpoint" : fmt::format("blind-{}", BlindName(blind))));
  } else {
    if (data.eval_untrained) {
      for (const auto& s : data.eval_splits) table.push_back(session.Evaluate(s, "untrained"));
    }
    session.Pretrain();
    for (const auto& s : data.eval_splits) table.push_back(session.Evaluate(s, "pretrained"));
    if (job == Job::kTrain || job == Job::kLearner) {
      session.FineTune();
      const std::string tag = learner::LearnerConfigSection().Read(cfg).method;
      for (const auto& s : data.eval_splits) table.push_back(session.Evaluate(s, tag));
    }
  }
  loop.StopActors();
  actors.Stop();
  const std::vector<ReadBack> evaluations = ReadEvaluations(run, table);
  PrintTable(evaluations);
  if (job == Job::kTrain || job == Job::kLearner) {
    PrintFineTuningGain(evaluations, learner::LearnerConfigSection().Read(cfg).method);
  }
  if (job != Job::kEval) {
    const std::string why = WriteCurvesPng(run.path());
    if (!why.empty()) spdlog::warn("curves.png not written: {}", why);
    std::printf("\nrun directory: %s (metrics.jsonl, curves.png, eval_*.jsonl)\n",
                run.path().string().c_str());
  }
}

void Run(Job job, const TrainArgs& a) {
  const config::Config cfg = LoadConfig(a.config);
  const RunConfig run_cfg = RunConfigSection().Read(cfg);
  InitLogging(run_cfg.log_level);
  // `budvln learner` runs no actor threads: run.threads is the process's
  // whole oneTBB budget, as --threads is for `budvln actor` (cmd_actor.cc:
  // otherwise scene builds start a worker per core of the host). The other
  // jobs also run their actor threads' arenas in this process.
  std::optional<tbb::global_control> tbb_budget;
  if (job == Job::kLearner) {
    tbb_budget.emplace(tbb::global_control::max_allowed_parallelism,
                       static_cast<size_t>(run_cfg.threads));
  }
  const auto data = learner::DataConfigSection().Read(cfg);
  if (job != Job::kEval && data.eval_blind != "none") {
    // A training run's evaluations are its results; an ablation is a
    // separate evaluation of its checkpoint.
    Fail("data.eval_blind: '{}' applies to `budvln eval` only (evaluate a checkpoint)",
         data.eval_blind);
  }
  if (job != Job::kEval) EnsureDataset(cfg, data);
  const auto mode = a.resume      ? RunDir::Mode::kResume
                    : a.overwrite ? RunDir::Mode::kOverwrite
                                  : RunDir::Mode::kCreate;
  RunDir run = RunDir::Open(run_cfg.root, run_cfg.name, mode, cfg);
  spdlog::info("run {} (id {}) in {}", run_cfg.name, run.run_id().Hex(), run.path().string());

  // Datasets the actors and the learner read (immutable from here on).
  std::map<std::string, env::Dataset> datasets;
  std::vector<std::string> splits = {"train"};
  if (job == Job::kEval) splits = {a.split};
  for (const auto& s : data.eval_splits) {
    if (job != Job::kEval) splits.push_back(s);
  }
  for (const auto& s : splits) datasets.emplace(s, env::ReadDataset(data.dir, s));

  const std::atomic<bool>& stop = InstallStopSignals();
  // `budvln learner` always serves actor processes; the other jobs only
  // when actors.external asks for it.
  const actors::ActorConfig actor_cfg = actors::ActorConfigSection().Read(cfg);
  const bool external = job == Job::kLearner || actor_cfg.external;
  transport::TransportConfig transport_config, actor_transport;
  if (external) {
    transport_config = transport::TransportConfigFor(cfg, "learner");
    actor_transport = transport::TransportConfigFor(cfg, "actor");
  } else {
    transport_config.backend = actor_transport.backend = "memory";
  }
  auto learner_transport =
      transport::Transport::Create(transport_config, fmt::format("learner {}", run_cfg.name));
  learner::LoopOptions loop_options;
  loop_options.stop_requested = &stop;
  const auto learner_cfg = learner::LearnerConfigSection().Read(cfg);
  loop_options.actor_timeout_seconds = learner_cfg.actor_timeout_seconds;
  loop_options.wait_for_actors_seconds = learner_cfg.wait_for_actors_seconds;
  // Remote actors may start long after the learner: it waits for them.
  if (job == Job::kLearner) loop_options.wait_for_actors_seconds = 0;
  learner::LearnerLoop loop(learner_transport.get(), run.run_id(), run_cfg.name, loop_options);
  LocalActors actors(cfg, &datasets, actor_transport, run.run_id());
  model::Threads threads(run_cfg.threads);
  learner::TrainingSession session(cfg, &run, &loop, &threads);
  if (job != Job::kLearner) actors.Start();
  loop.Announce(fmt::format("{} pid {} ({})", HostName(), ::getpid(), run.path().string()));
  if (job == Job::kLearner) {
    spdlog::info(
        "learner of run {} (id {}) on {} domain {}: waiting for actors ('budvln actor --config "
        "... --set actors.join={}')",
        run_cfg.name, run.run_id().Hex(), transport_config.backend, transport_config.domain_id,
        run_cfg.name);
  } else if (!external) {
    spdlog::info("{} in-process actors over the in-memory transport (actors.external: false)",
                 actor_cfg.in_process);
  }
  try {
    RunJobs(job, a, cfg, data, session, run, loop, actors);
  } catch (const learner::Interrupted&) {
    loop.StopActors();
    actors.Stop();
    std::fprintf(stderr,
                 "\ninterrupted: %s keeps its last checkpoint; continue with the same command "
                 "and --resume\n",
                 run.path().string().c_str());
    throw ExitStatus{130};
  }
}

void Register(CLI::App* app, const char* name, const char* help, Job job) {
  static std::map<std::string, TrainArgs> storage;
  TrainArgs* args = &storage[name];
  auto* cmd = app->add_subcommand(name, help);
  AddConfigOptions(cmd, &args->config);
  if (job == Job::kEval) {
    cmd->add_option("--checkpoint", args->checkpoint, "Checkpoint to evaluate")->required();
    cmd->add_option("--split", args->split, "Split to evaluate")->required();
  }
  cmd->add_flag("--overwrite", args->overwrite, "Replace an existing run directory");
  cmd->add_flag("--resume", args->resume, "Continue in an existing run directory");
  cmd->callback([args, job] { Run(job, *args); });
}

}  // namespace

void RegisterTrainCommands(CLI::App* app) {
  Register(app, "train",
           "Pretrain (IL), fine-tune (learner.method), evaluate: learner + actor threads",
           Job::kTrain);
  Register(app, "pretrain", "IL pretraining on oracle demonstrations, then evaluation",
           Job::kPretrain);
  Register(app, "eval", "Evaluate a checkpoint on a split", Job::kEval);
  Register(app, "learner",
           "The learner of `train` alone: pretrain, fine-tune and evaluate with the actors that "
           "join (`budvln actor`, any host, any number, any order)",
           Job::kLearner);
}

}  // namespace budvln::apps
