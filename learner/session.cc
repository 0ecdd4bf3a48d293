#include "learner/session.h"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "core/rng.h"
#include "env/confidence.h"
#include "model/checkpoint.h"

namespace budvln::learner {

namespace {

// Weight broadcast latencies heard during an update (LearnerLoop).
nlohmann::json LatencyJson(const std::vector<double>& seconds) {
  double sum = 0, max = 0;
  for (double s : seconds) {
    sum += s;
    max = std::max(max, s);
  }
  return {{"samples", seconds.size()},
          {"mean_seconds", seconds.empty() ? 0.0 : sum / double(seconds.size())},
          {"max_seconds", max}};
}

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU time of this process, every thread.
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The live progress line: rewritten in place on a terminal; on a pipe or a
// file only the reports marked `keep` are written, one per line.
class ProgressLine {
 public:
  ProgressLine() : tty_(isatty(fileno(stderr)) != 0) {}
  ~ProgressLine() { End(); }
  void Show(const std::string& text, bool keep) {
    if (tty_) {
      std::fprintf(stderr, "\r%s\x1b[K", text.c_str());
      open_ = true;
    } else if (keep) {
      std::fprintf(stderr, "%s\n", text.c_str());
    }
  }
  void End() {
    if (open_) std::fprintf(stderr, "\n");
    open_ = false;
  }

 private:
  bool tty_;
  bool open_ = false;
};

std::array<uint64_t, kNumVerdicts> InboxCounts(const RolloutInbox& inbox) {
  std::array<uint64_t, kNumVerdicts> c{};
  for (int v = 0; v < kNumVerdicts; ++v) c[v] = inbox.count(static_cast<Verdict>(v));
  return c;
}

// What the inbox decided about the rollouts that arrived during one round
// (accepted, unknown_task, duplicate, stale, malformed).
nlohmann::json InboxDelta(const std::array<uint64_t, kNumVerdicts>& before,
                          const RolloutInbox& inbox) {
  nlohmann::json j = nlohmann::json::object();
  for (int v = 0; v < kNumVerdicts; ++v) {
    j[VerdictName(static_cast<Verdict>(v))] = inbox.count(static_cast<Verdict>(v)) - before[v];
  }
  return j;
}

GroRoute RouteOf(Method m) {
  switch (m) {
    case Method::kRectOnly:
      return GroRoute::kNeverGroup;
    case Method::kGrpoOnly:
      return GroRoute::kAlwaysGroup;
    default:
      return GroRoute::kAdaptive;
  }
}

}  // namespace

const config::Section<PretrainConfig>& PretrainConfigSection() {
  using C = PretrainConfig;
  static const auto* section =
      &(new config::Section<C>("pretrain"))
           ->Key("updates", &C::updates, "IL optimizer steps of the pretraining phase", {.min = 0})
           .Key("instructions_per_update", &C::instructions_per_update,
                "Demonstrations per IL update", {.min = 1, .max = 4096})
           .Key("lr", &C::lr, "Learning rate of the pretraining phase", {.min = 0})
           .Key("finetune_lr", &C::finetune_lr, "Learning rate of the fine-tuning phase",
                {.min = 0})
           .Key("freeze_visual_in_finetune", &C::freeze_visual_in_finetune,
                "Freeze the visual encoder when fine-tuning (actors then ship features)")
           .Key("checkpoint", &C::checkpoint,
                "Start from this checkpoint (e.g. another run's pretrained.ckpt) instead of "
                "pretraining ('' = pretrain)")
           .Key("eval_every", &C::eval_every,
                "Updates between evaluations of data.eval_splits while pretraining, to see "
                "where IL stops improving (0: none; the pretrained weights are evaluated anyway)",
                {.min = 0});
  return *section;
}

namespace {
// The names of the Blind values, the choices of data.eval_blind and
// data.train_blind.
std::vector<std::string> BlindChoices() {
  std::vector<std::string> names;
  for (int b = 0; b < kNumBlinds; ++b) names.push_back(BlindName(static_cast<Blind>(b)));
  return names;
}
}  // namespace

const config::Section<DataConfig>& DataConfigSection() {
  using C = DataConfig;
  static const auto* section =
      &(new config::Section<C>("data"))
           ->Key("dir", &C::dir, "Dataset root (<dir>/<split>/<split>.json.gz)")
           .Key("generate_preset", &C::generate_preset,
                "Preset `budvln train` generates into data.dir when it is missing ('' = never)")
           .Key("eval_splits", &C::eval_splits, "Splits evaluated at the end of a run")
           .Key("eval_max_episodes", &C::eval_max_episodes,
                "Evaluate at most this many episodes per split (0: all)", {.min = 0})
           .Key("eval_untrained", &C::eval_untrained,
                "Also evaluate the untrained policy before pretraining (a table row)")
           .Key("eval_blind", &C::eval_blind,
                "Evaluate without the instruction (every word unknown) or without vision (grey "
                "frames), to measure what the agent relies on (none, instruction, vision)",
                {.choices = BlindChoices()})
           .Key("train_blind", &C::train_blind,
                "Train (and evaluate) without the instruction or without vision: a unimodal "
                "baseline (none, instruction, vision)",
                {.choices = BlindChoices()});
  return *section;
}

TrainingSession::TrainingSession(const config::Config& config, RunDir* run, LearnerLoop* loop,
                                 const model::Threads* threads)
    : config_(config),
      learner_(LearnerConfigSection().Read(config)),
      pretrain_(PretrainConfigSection().Read(config)),
      data_(DataConfigSection().Read(config)),
      model_(model::ModelConfigSection().Read(config)),
      seed_(RunConfigSection().Read(config).seed),
      run_(run),
      loop_(loop),
      threads_(threads),
      started_(NowSeconds()),
      store_(run->File("state")) {
  MethodFromName(learner_.method);  // validates early
  current_ = MakePolicy(false);
}

const env::Dataset& TrainingSession::dataset(const std::string& split) {
  auto it = datasets_.find(split);
  if (it == datasets_.end()) {
    it = datasets_.emplace(split, env::ReadDataset(data_.dir, split)).first;
    if (it->second.vocab.size() > static_cast<size_t>(model_.vocab_size)) {
      Fail("{}: vocabulary of {} words exceeds model.vocab_size {}", data_.dir,
           it->second.vocab.size(), model_.vocab_size);
    }
    // The learner reads instructions only to train on them (Tokens()); the
    // actors hide their own copies by the tasks' `blind`.
    if (TrainBlind() == Blind::kInstruction) {
      for (Episode& e : it->second.episodes) {
        e.instruction_tokens = env::HideWords(e.instruction_tokens);
      }
    }
  }
  return it->second;
}

std::unique_ptr<model::Policy> TrainingSession::MakePolicy(bool freeze_visual) const {
  auto p = std::make_unique<model::Policy>(model_);
  if (current_) p->params().CopyValuesFrom(current_->params());
  if (freeze_visual) p->params().SetTrainable(model::Group::kVisual, false);
  return p;
}

TokenLookup TrainingSession::Tokens() {
  return [this](const std::string& split, int64_t id) -> const std::vector<int32_t>& {
    const Episode* e = dataset(split).Find(id);
    BUDVLN_CHECK(e != nullptr) << "accepted rollout of unknown episode " << id;
    return e->instruction_tokens;
  };
}

void TrainingSession::LoadWeights(const std::string& checkpoint) {
  model::LoadCheckpoint(checkpoint, &current_->params());
}

bool TrainingSession::Resume() {
  std::optional<RunState> s = store_.Load();
  if (!s) return false;
  model::LoadCheckpoint(store_.BaseFile(*s).string(), &current_->params());
  run_->RewindMetrics(s->metrics_lines);
  state_ = *s;
  version_ = s->version;
  env_steps_ = s->env_steps;
  next_task_id_ = s->next_task_id;
  started_ = NowSeconds() - s->wall_seconds;
  learner_seconds_ = s->learner_seconds;
  cpu_base_ = s->cpu_seconds - ProcessCpuSeconds();
  loop_->set_totals(s->actor_totals);
  loop_->set_last_status(s->actor_last);
  spdlog::info(
      "resuming after {}{} (weights version {})",
      s->finished.empty() ? "the start" : s->finished.back(),
      s->phase ? fmt::format(", {} update {}", s->phase->phase, s->phase->updates_done) : "",
      version_);
  return true;
}

void TrainingSession::Commit(const Trainer* trainer, const std::string& phase, int updates_done,
                             const TaskScheduler::Position& position,
                             const DaggerAggregate* aggregate, int iterations_done) {
  state_.version = version_;
  state_.env_steps = env_steps_;
  state_.next_task_id = next_task_id_;
  state_.wall_seconds = NowSeconds() - started_;
  state_.metrics_lines = run_->metrics_lines();
  state_.learner_seconds = learner_seconds_;
  state_.cpu_seconds = CpuSeconds();
  state_.actor_totals = loop_->totals();
  state_.actor_last = loop_->last_status();
  std::string trained, optimizer, aggregated;
  if (trainer) {
    state_.phase =
        PhaseProgress{phase, updates_done, position, iterations_done, aggregate != nullptr};
    trained = model::SerializeCheckpoint(trainer->policy().params());
    optimizer = trainer->optimizer().SerializeState();
    if (aggregate) aggregated = aggregate->Serialize();
  } else {
    state_.phase.reset();
  }
  store_.Save(&state_, model::SerializeCheckpoint(current_->params()), trained, optimizer,
              aggregated);
}

void TrainingSession::Finish(const std::string& stage) {
  state_.finished.push_back(stage);
  Commit(nullptr, "", 0, {});
}

void TrainingSession::Pretrain() {
  if (state_.Finished("pretrain")) return;
  if (!pretrain_.checkpoint.empty()) {
    // A shared start (experiments compare methods from one pretrained policy).
    LoadWeights(pretrain_.checkpoint);
  } else {
    RunPhase(Method::kIl, pretrain_.updates, pretrain_.instructions_per_update, "pretrain");
  }
  model::SaveCheckpoint(run_->File("pretrained.ckpt").string(), current_->params());
  Finish("pretrain");
}

void TrainingSession::FineTune() {
  if (state_.Finished("finetune")) return;
  const Method m = MethodFromName(learner_.method);
  if (m == Method::kDagger) {
    RunDagger("finetune");
  } else {
    RunPhase(m, learner_.updates, learner_.instructions_per_update, "finetune");
  }
  model::SaveCheckpoint(run_->File("finetuned.ckpt").string(), current_->params());
  Finish("finetune");
}

void TrainingSession::RunPhase(Method method, int updates, int per_update,
                               const std::string& phase) {
  if (updates == 0) return;
  const bool finetune = phase != "pretrain";
  const bool freeze = finetune && pretrain_.freeze_visual_in_finetune;

  const bool uses_grpo = method == Method::kBudvln || method == Method::kGrpoOnly;
  std::unique_ptr<model::Policy> reference;
  if (uses_grpo && learner_.kl_beta > 0) reference = MakePolicy(true);
  model::AdamWOptions optim = model::AdamWOptionsFrom(model_);
  optim.lr = finetune ? pretrain_.finetune_lr : pretrain_.lr;
  optim.total_steps = updates;
  optim.warmup_steps = std::min(optim.warmup_steps, std::max(1, updates / 10));
  Trainer trainer(learner_, optim, MakePolicy(freeze), std::move(reference), threads_);

  const env::Dataset& train = dataset("train");
  std::vector<int64_t> ids;
  for (const auto& e : train.episodes) ids.push_back(e.episode_id);
  const auto lease = std::chrono::duration_cast<TaskScheduler::Clock::duration>(
      std::chrono::duration<double>(learner_.lease_seconds));
  TaskScheduler scheduler("train", ids, MixSeed(seed_, HashName(phase)), lease);
  InboxConfig icfg;
  icfg.max_policy_lag = learner_.max_policy_lag + learner_.publish_every - 1;
  icfg.max_steps = config_.GetInt("env.max_steps");
  RolloutInbox inbox(icfg, &scheduler);

  int first = 1;
  if (state_.phase && state_.phase->phase == phase) {
    // Resumed inside this phase: the checkpoint's weights were published as
    // version_ when it was taken.
    model::LoadCheckpoint(store_.TrainerFile(state_).string(), &trainer.policy().params());
    const std::string optimizer = store_.OptimizerFile(state_).string();
    trainer.optimizer().RestoreState(ReadFile(optimizer), optimizer);
    scheduler.set_position(state_.phase->position);
    first = state_.phase->updates_done + 1;
    loop_->Publish(trainer.policy(), version_);
  } else {
    scheduler.set_position({0, 0, next_task_id_});
    loop_->Publish(trainer.policy(), ++version_);
  }
  bool unpublished = false;  // the trained weights differ from the published ones
  // Policy lag, in optimizer updates: how many updates the trained weights
  // are ahead of the weights that produced a rollout (0 in every update
  // with publish_every = 1 and synchronous rounds).
  int applied_updates = 0;
  std::map<uint64_t, int> applied_at_publish = {{version_, 0}};
  auto publish = [&] {
    loop_->Publish(trainer.policy(), ++version_);
    applied_at_publish[version_] = applied_updates;
    unpublished = false;
  };
  ProgressLine progress;
  const Protocol protocol = ProtocolOf(method);
  for (int u = first; u <= updates; ++u) {
    const int iteration = (u - 1) * learner_.dagger_epochs / std::max(1, updates);
    const float beta = static_cast<float>(std::pow(learner_.dagger_p, iteration + 1));
    const TaskScheduler::Position before = scheduler.position();
    Task how;
    how.protocol = protocol;
    how.dagger_beta = beta;
    how.group_size = learner_.group_size;
    how.route = RouteOf(method);
    how.temperature = method == Method::kDagger ? 1.f : static_cast<float>(learner_.temperature);
    how.observations = freeze ? ObsKind::kFeatures : ObsKind::kPixels;
    how.blind = TrainBlind();
    std::vector<Task> tasks = scheduler.Issue(how, per_update, TaskScheduler::Clock::now());
    const auto inbox_before = InboxCounts(inbox);
    std::vector<Rollout> rollouts;
    try {
      rollouts = loop_->Round(std::move(tasks), &scheduler, &inbox, {});
    } catch (const Interrupted&) {
      // Keep every finished update: the round in progress is redone on resume.
      progress.End();
      if (!unpublished) Commit(&trainer, phase, u - 1, before);
      throw;
    }
    const double update_started = NowSeconds();
    const UpdateStats s = trainer.Update(rollouts, Tokens());
    learner_seconds_ += NowSeconds() - update_started;
    nlohmann::json lag = nlohmann::json::object();
    for (const Rollout& r : rollouts) {
      const auto at = applied_at_publish.find(r.policy_version);
      const std::string key =
          at == applied_at_publish.end() ? "unknown" : std::to_string(applied_updates - at->second);
      lag[key] = lag.value(key, 0) + 1;
    }
    applied_updates += s.applied ? 1 : 0;
    unpublished = unpublished || s.applied;
    if (unpublished && u % learner_.publish_every == 0) publish();
    LogUpdate(phase, u, s, rollouts, InboxDelta(inbox_before, inbox), {{"policy_lag", lag}});
    progress.Show(fmt::format("[{}] update {}/{}  loss {:.4f}  groups {} rect {}  |g| {:.3g}  {}",
                              phase, u, updates, s.loss, s.groups, s.rectifications, s.grad_norm,
                              s.applied ? "" : s.rejected_reason),
                  true);
    const int eval_every = finetune ? learner_.eval_every : pretrain_.eval_every;
    if (eval_every > 0 && u % eval_every == 0 && u < updates) {
      progress.End();
      if (unpublished) publish();
      EvaluateDuring(phase, u, trainer.policy());
      Commit(&trainer, phase, u, scheduler.position());
    } else if (u % learner_.checkpoint_every == 0) {
      model::SaveCheckpoint(run_->File(phase + ".ckpt").string(), trainer.policy().params());
      if (!unpublished) Commit(&trainer, phase, u, scheduler.position());
    }
  }
  progress.End();
  next_task_id_ = scheduler.position().next_task_id;
  current_ = MakePolicy(false);
  current_->params().CopyValuesFrom(trainer.policy().params());
  if (unpublished) loop_->Publish(*current_, ++version_);
}

void TrainingSession::RunDagger(const std::string& phase) {
  const int iterations = learner_.dagger_iterations;
  if (iterations == 0) return;
  const int per_iteration = learner_.dagger_episodes_per_iteration;
  const int per_update = learner_.instructions_per_update;
  const bool freeze = pretrain_.freeze_visual_in_finetune;
  // The learning-rate schedule needs the number of updates ahead: that of an
  // aggregate that never reaches its budget (an upper bound).
  int planned = 0;
  for (int i = 0; i < iterations; ++i) {
    planned += learner_.dagger_epochs * ((per_iteration * (i + 1) + per_update - 1) / per_update);
  }
  model::AdamWOptions optim = model::AdamWOptionsFrom(model_);
  optim.lr = pretrain_.finetune_lr;
  optim.total_steps = planned;
  optim.warmup_steps = std::min(optim.warmup_steps, std::max(1, planned / 10));
  Trainer trainer(learner_, optim, MakePolicy(freeze), nullptr, threads_);
  DaggerAggregate aggregate(static_cast<size_t>(learner_.dagger_memory_mb) << 20, run_->run_id());

  const env::Dataset& train = dataset("train");
  std::vector<int64_t> ids;
  for (const auto& e : train.episodes) ids.push_back(e.episode_id);
  TaskScheduler scheduler("train", ids, MixSeed(seed_, HashName(phase)),
                          std::chrono::duration_cast<TaskScheduler::Clock::duration>(
                              std::chrono::duration<double>(learner_.lease_seconds)));
  InboxConfig icfg;
  icfg.max_policy_lag = 0;  // every iteration collects with the weights it starts from
  icfg.max_steps = config_.GetInt("env.max_steps");
  RolloutInbox inbox(icfg, &scheduler);

  int first = 0, u = 0;
  if (state_.phase && state_.phase->phase == phase) {
    model::LoadCheckpoint(store_.TrainerFile(state_).string(), &trainer.policy().params());
    const std::string optimizer = store_.OptimizerFile(state_).string();
    trainer.optimizer().RestoreState(ReadFile(optimizer), optimizer);
    const std::string aggregated = store_.AggregateFile(state_).string();
    aggregate.Restore(ReadFile(aggregated), aggregated);
    scheduler.set_position(state_.phase->position);
    first = state_.phase->iterations_done;
    u = state_.phase->updates_done;
    loop_->Publish(trainer.policy(), version_);
  } else {
    scheduler.set_position({0, 0, next_task_id_});
    loop_->Publish(trainer.policy(), ++version_);
  }
  ProgressLine progress;
  for (int it = first; it < iterations; ++it) {
    const TaskScheduler::Position before = scheduler.position();
    const int updates_before = u;
    Task how;
    how.protocol = Protocol::kDagger;
    how.dagger_beta = static_cast<float>(std::pow(learner_.dagger_p, it + 1));
    how.expert = learner_.dagger_expert == "waypoints" ? Expert::kWaypoints : Expert::kGoal;
    how.temperature = 1.f;  // the policy's own actions are sampled
    how.observations = freeze ? ObsKind::kFeatures : ObsKind::kPixels;
    how.blind = TrainBlind();
    std::vector<Task> tasks = scheduler.Issue(how, per_iteration, TaskScheduler::Clock::now());
    const auto inbox_before = InboxCounts(inbox);
    std::vector<Rollout> collected;
    try {
      collected =
          loop_->Round(std::move(tasks), &scheduler, &inbox, [&](size_t done, size_t total) {
            progress.Show(fmt::format("[{}] dagger iteration {}/{}: "
                                      "collecting {}/{} episodes",
                                      phase, it + 1, iterations, done, total),
                          done == total);
          });
    } catch (const Interrupted&) {
      // Every finished iteration is kept; this one is redone on resume.
      progress.End();
      Commit(&trainer, phase, u, before, &aggregate, it);
      throw;
    }
    aggregate.Add(collected);
    nlohmann::json inbox_delta = InboxDelta(inbox_before, inbox);
    bool applied = false;
    for (int epoch = 0; epoch < learner_.dagger_epochs; ++epoch) {
      const uint64_t order = MixSeed(MixSeed(seed_, HashName(phase)), (uint64_t(it) << 32) | epoch);
      for (const std::vector<Rollout>& batch : aggregate.Epoch(order, per_update)) {
        const double update_started = NowSeconds();
        const UpdateStats s = trainer.Update(batch, Tokens());
        learner_seconds_ += NowSeconds() - update_started;
        applied = applied || s.applied;
        ++u;
        // The iteration's collection is booked on its first update.
        LogUpdate(phase, u, s, collected, inbox_delta,
                  {{"dagger",
                    {{"iteration", it + 1},
                     {"epoch", epoch + 1},
                     {"beta", how.dagger_beta},
                     {"aggregate_trajectories", aggregate.size()},
                     {"aggregate_mb", aggregate.bytes() / double(1 << 20)},
                     {"evicted", aggregate.evicted()}}}});
        collected.clear();
        inbox_delta = InboxDelta(InboxCounts(inbox), inbox);  // all zero: nothing arrives now
        progress.Show(fmt::format("[{}] dagger iteration {}/{} epoch {}/{}  update {}  loss {:.4f}"
                                  "  aggregate {}  {}",
                                  phase, it + 1, iterations, epoch + 1, learner_.dagger_epochs, u,
                                  s.loss, aggregate.size(), s.applied ? "" : s.rejected_reason),
                      false);
      }
    }
    progress.End();
    if (applied) loop_->Publish(trainer.policy(), ++version_);
    const int every = learner_.eval_every;
    if (every > 0 && u / every > updates_before / every && it + 1 < iterations) {
      EvaluateDuring(phase, u, trainer.policy());
    }
    Commit(&trainer, phase, u, scheduler.position(), &aggregate, it + 1);
  }
  next_task_id_ = scheduler.position().next_task_id;
  current_ = MakePolicy(false);
  current_->params().CopyValuesFrom(trainer.policy().params());
}

void TrainingSession::LogUpdate(const std::string& phase, int update, const UpdateStats& s,
                                const std::vector<Rollout>& rollouts, const nlohmann::json& inbox,
                                const nlohmann::json& extra) {
  nlohmann::json triggers = nlohmann::json::object();
  uint64_t steps = 0;
  int probe_success = 0, probes = 0;
  for (const Rollout& r : rollouts) {
    for (const auto& t : r.trajectories) steps += t.steps.size();
    if (r.kind == RolloutKind::kGroup || r.kind == RolloutKind::kRectification ||
        (r.kind == RolloutKind::kEval && !r.trajectories.empty() && phase != "eval")) {
      ++probes;
      const std::string name = EndReasonName(r.probe_end);
      triggers[name] = triggers.value(name, 0) + 1;
      if (r.kind == RolloutKind::kGroup && r.trajectories[0].metrics.success > 0) ++probe_success;
    }
  }
  env_steps_ += steps;
  // Rectification samples' oracle continuations: how much each one teaches.
  double continuation_steps = 0;
  int rectifications = 0;
  for (const Rollout& r : rollouts) {
    if (r.kind != RolloutKind::kRectification || r.trajectories.empty()) continue;
    continuation_steps += static_cast<double>(r.trajectories[0].steps.size()) - r.prefix_length;
    ++rectifications;
  }
  nlohmann::json j = {
      {"phase", phase},
      {"update", update},
      {"version", version_},
      {"applied", s.applied},
      {"loss",
       {{"total", s.loss}, {"grpo", s.loss_grpo}, {"rect", s.loss_rect}, {"il", s.loss_il}}},
      {"routes",
       {{"groups", s.groups},
        {"rectifications", s.rectifications},
        {"degenerate_groups", s.degenerate_groups},
        {"demos", s.demos},
        {"dagger", s.dagger}}},
      {"probe_success_rate", probes ? double(probe_success) / probes : 0.0},
      {"rect_continuation_steps", rectifications ? continuation_steps / rectifications : 0.0},
      {"triggers", triggers},
      {"reward", {{"mean", s.reward_mean}, {"std", s.reward_std}}},
      {"advantage_abs_mean", s.advantage_abs_mean},
      {"kl", s.kl},
      {"clip_fraction", s.clip_fraction},
      {"ratio_mean", s.mean_ratio},
      {"grad_norm", s.grad_norm},
      {"lr", s.lr},
      {"trajectory_steps", s.trajectory_steps},
      {"env_steps", env_steps_},
      {"weights_latency", LatencyJson(loop_->TakeWeightsLatencies())},
      {"learner_seconds", learner_seconds_},
      {"cpu_seconds", CpuSeconds()},
      {"actors", ActorTotalsJson(loop_->totals())},
      {"inbox", inbox},
      {"resent_tasks", loop_->resent_tasks()},
      {"rejected_samples", RejectedJson(loop_->bad_samples())},
      {"wall_seconds", NowSeconds() - started_}};
  if (!s.applied) j["rejected"] = s.rejected_reason;
  j.update(extra);
  run_->AppendMetrics(j.dump());
}

namespace {
Blind BlindNamed(const std::string& name) {
  for (int b = 0; b < kNumBlinds; ++b) {
    if (name == BlindName(static_cast<Blind>(b))) return static_cast<Blind>(b);
  }
  return Blind::kNone;  // unreachable: the config's choices are checked on reading
}
}  // namespace

Blind TrainingSession::EvalBlind() const {
  const Blind eval = BlindNamed(data_.eval_blind);
  return eval != Blind::kNone ? eval : TrainBlind();
}

Blind TrainingSession::TrainBlind() const { return BlindNamed(data_.train_blind); }

double TrainingSession::CpuSeconds() const { return cpu_base_ + ProcessCpuSeconds(); }

EvalSummary TrainingSession::Evaluate(const std::string& split, const std::string& tag) {
  const std::string stage = "eval/" + tag + "/" + split;
  if (state_.Finished(stage)) return {split, tag, state_.evaluations.at(stage)};
  EvalSummary summary = RunEvaluation(split, tag, *current_);
  state_.evaluations[stage] = summary.mean;
  Finish(stage);
  return summary;
}

void TrainingSession::EvaluateDuring(const std::string& phase, int update,
                                     const model::Policy& weights) {
  const std::string tag = fmt::format("{}-{}", phase, update);
  for (const std::string& split : data_.eval_splits) {
    const std::string stage = "eval/" + tag + "/" + split;
    if (state_.Finished(stage)) continue;
    const EvalSummary e = RunEvaluation(split, tag, weights);
    spdlog::info("[{}] {} SR {:.1f} SPL {:.1f} NE {:.2f} ({} episodes)", tag, split,
                 100 * e.mean.success, 100 * e.mean.spl, e.mean.distance_to_goal, e.mean.episodes);
    state_.evaluations[stage] = e.mean;
    state_.finished.push_back(stage);
  }
}

std::string EvalFileName(const std::string& tag, const std::string& split) {
  return "eval_" + tag + "_" + split + ".jsonl";
}

EvalSummary TrainingSession::RunEvaluation(const std::string& split, const std::string& tag,
                                           const model::Policy& weights) {
  const env::Dataset& ds = dataset(split);
  std::vector<int64_t> ids;
  for (const auto& e : ds.episodes) {
    if (data_.eval_max_episodes > 0 && static_cast<int>(ids.size()) >= data_.eval_max_episodes) {
      break;
    }
    ids.push_back(e.episode_id);
  }
  TaskScheduler scheduler(split, ids, seed_,
                          std::chrono::duration_cast<TaskScheduler::Clock::duration>(
                              std::chrono::duration<double>(learner_.lease_seconds)));
  scheduler.set_position({0, 0, next_task_id_});
  InboxConfig icfg;
  icfg.max_policy_lag = 0;
  icfg.max_steps = config_.GetInt("env.max_steps");
  RolloutInbox inbox(icfg, &scheduler);
  // `weights` are those of version_ (a resumed run publishes them again
  // under the same version).
  if (version_ == 0) ++version_;
  if (loop_->published_version() != version_) loop_->Publish(weights, version_);
  ProgressLine progress;
  const auto inbox_before = InboxCounts(inbox);
  Task how;
  how.protocol = Protocol::kEval;
  how.temperature = 0.f;  // greedy
  how.blind = EvalBlind();
  auto tasks = scheduler.IssueEach(how, ids, TaskScheduler::Clock::now());
  const auto rollouts =
      loop_->Round(std::move(tasks), &scheduler, &inbox, [&](size_t done, size_t total) {
        progress.Show(fmt::format("[eval {} {}] {}/{} episodes", tag, split, done, total),
                      done == total || done % 25 == 0);
      });
  progress.End();
  next_task_id_ = scheduler.position().next_task_id;

  env::MetricsTable table;
  std::vector<env::EvaluatedEpisode> evaluated;
  env::Predictions predictions;
  std::ofstream per_episode(run_->File(EvalFileName(tag, split)));
  const double turn = config_.GetFloat("env.turn_deg") * M_PI / 180.0;
  for (const Rollout& r : rollouts) {
    if (r.trajectories.empty()) continue;  // the actor could not run it (counted there)
    const Trajectory& t = r.trajectories[0];
    table.Add(r.episode_id, t.metrics);
    const Episode* episode = ds.Find(r.episode_id);
    BUDVLN_CHECK(episode != nullptr);  // the inbox accepts only the split's episodes
    evaluated.push_back({r.episode_id, episode->trajectory_id, t.metrics});
    const auto& m = t.metrics;
    per_episode << nlohmann::json{{"episode_id", r.episode_id},
                                  {"trajectory_id", episode->trajectory_id},
                                  {"ne", m.distance_to_goal},
                                  {"success", m.success},
                                  {"oracle_success", m.oracle_success},
                                  {"spl", m.spl},
                                  {"ndtw", m.ndtw},
                                  {"sdtw", m.sdtw},
                                  {"path_length", m.path_length},
                                  {"steps", m.steps_taken}}
                       .dump()
                << "\n";
    auto& pred = predictions[r.episode_id];
    for (size_t i = 0; i < t.positions.size(); ++i) {
      env::PredictionStep p;
      p.position = {t.positions[i][0], t.positions[i][1], t.positions[i][2]};
      if (i < t.steps.size()) {
        p.heading = t.steps[i].pose.yaw;
      } else if (!t.steps.empty()) {
        const Step& last = t.steps.back();
        p.heading = last.pose.yaw + (last.action == Action::kTurnLeft    ? turn
                                     : last.action == Action::kTurnRight ? -turn
                                                                         : 0.0);
        p.stop = last.action == Action::kStop;
      }
      pred.push_back(p);
    }
  }
  env::WritePredictions(predictions,
                        run_->File("predictions_" + tag + "_" + split + ".json").string());
  EvalSummary summary{split, tag, table.Mean()};
  // 95% intervals, bootstrapped over reference paths (env/confidence.h).
  nlohmann::json ci = nlohmann::json::object();
  int64_t paths = 0;
  if (!evaluated.empty()) {
    const env::Summary s = env::Summarize(evaluated, {});
    paths = s.paths;
    for (int i = 0; i < env::kNumReportedMetrics; ++i) {
      const env::Interval& v = s.metrics[i];
      ci[env::kReportedMetrics[i].name] = {v.low, v.high};
    }
  }
  nlohmann::json j = {{"phase", "eval"},
                      {"tag", tag},
                      {"split", split},
                      {"blind", BlindName(how.blind)},
                      {"version", version_},
                      {"env_steps", env_steps_},
                      {"wall_seconds", NowSeconds() - started_},
                      {"cpu_seconds", CpuSeconds()},
                      {"metrics", MeanMetricsJson(summary.mean)},
                      {"ci95", ci},
                      {"paths", paths},
                      {"inbox", InboxDelta(inbox_before, inbox)},
                      {"resent_tasks", loop_->resent_tasks()}};
  run_->AppendMetrics(j.dump());
  return summary;
}

}  // namespace budvln::learner
