// One training phase of TrainingSession (IL pretraining, or fine-tuning
// with BudVLN, Rect only, GRPO only or IL): rounds of tasks to the actors,
// the rollouts that come back turned into one optimizer update each, the
// weights published, one metrics.jsonl line per update (LogUpdate, also
// DAgger's), evaluations and checkpoints on their schedules.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "core/rng.h"
#include "learner/session.h"
#include "learner/session_internal.h"
#include "model/checkpoint.h"

namespace budvln::learner {

using session_internal::InboxCounts;
using session_internal::InboxDelta;
using session_internal::NowSeconds;
using session_internal::ProgressLine;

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

void TrainingSession::RunPhase(Method method, int updates, int per_update,
                               const std::string& phase) {
  if (updates == 0) return;
  const bool finetune = phase != "pretrain";
  const bool freeze = finetune && pretrain_.freeze_visual_in_finetune;

  const bool uses_grpo = method == Method::kBudvln || method == Method::kGrpoOnly;
  std::unique_ptr<model::Policy> reference;
  if (uses_grpo && learner_.kl_beta > 0) reference = MakePolicy(true);
  model::AdamWOptions optim =
      model::AdamWOptionsFrom(model_, finetune ? pretrain_.finetune_lr : pretrain_.lr, updates);
  optim.warmup_steps = std::min(optim.warmup_steps, std::max(1, updates / 10));
  Trainer trainer(learner_, optim, MakePolicy(freeze), std::move(reference), threads_);

  const env::Dataset& train = dataset("train");
  std::vector<int64_t> ids;
  for (const auto& e : train.episodes) ids.push_back(e.episode_id);
  const auto lease = std::chrono::duration_cast<TaskScheduler::Clock::duration>(
      std::chrono::duration<double>(learner_.lease_seconds));
  TaskScheduler scheduler("train", ids, MixSeed(seed_, HashName(phase)), lease);
  RolloutInbox inbox(InboxFor(learner_.max_policy_lag + learner_.publish_every - 1), &scheduler);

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
    how.observations = TrainObservations(freeze);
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

}  // namespace budvln::learner
