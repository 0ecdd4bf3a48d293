// DAgger's fine-tuning phase of TrainingSession (learner/dagger.h):
// iterations of collection with beta = p^(i+1) (the expert's actions
// executed with probability beta, every visited state labelled), the
// aggregate of every iteration so far, and retraining epochs over it.
// Committed between iterations.
#include <algorithm>
#include <chrono>
#include <cmath>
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
  model::AdamWOptions optim = model::AdamWOptionsFrom(model_, pretrain_.finetune_lr, planned);
  optim.warmup_steps = std::min(optim.warmup_steps, std::max(1, planned / 10));
  Trainer trainer(learner_, optim, MakePolicy(freeze), nullptr, threads_);
  DaggerAggregate aggregate(static_cast<size_t>(learner_.dagger_memory_mb) << 20, run_->run_id());

  const env::Dataset& train = dataset("train");
  std::vector<int64_t> ids;
  for (const auto& e : train.episodes) ids.push_back(e.episode_id);
  TaskScheduler scheduler("train", ids, MixSeed(seed_, HashName(phase)),
                          std::chrono::duration_cast<TaskScheduler::Clock::duration>(
                              std::chrono::duration<double>(learner_.lease_seconds)));
  // Lag 0: every iteration collects with the weights it starts from.
  RolloutInbox inbox(InboxFor(0), &scheduler);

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
    how.observations = TrainObservations(freeze);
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

}  // namespace budvln::learner
