// RunState: where a training run stands, so that `--resume` continues it and
// ends exactly where the uninterrupted run would have ended.
//
// <run>/state/ holds
//   state.json            the commit point, written atomically last
//   base-<seq>.ckpt       the weights between phases (during a phase: the
//                         weights the phase started from)
//   trainer-<seq>.ckpt    during a phase: the weights being trained
//   optimizer-<seq>.bin   during a phase: AdamW's step and moments
//   aggregate-<seq>.bin   during a DAgger phase: the aggregated dataset
//                         (learner/dagger.h)
// A save writes the <seq> files first, then state.json naming them, then
// removes the files of older sequences; a crash at any point leaves the last
// committed state whole.
//
// What state.json records: the stages finished (with the evaluation means the
// final table prints), the phase in progress (updates done, the task
// scheduler's position), the weights version, env steps so far, the next task
// id, the wall time used, and how many lines of metrics.jsonl belong to this
// state (a resumed run drops the later lines, then appends what it redoes).
// Nothing else needs saving: rounds are synchronous, so at a checkpoint no
// task is outstanding, and a rollout depends only on the weights version and
// the task's seed (derived from the run seed and the task id).
//
// Thread safety: not thread-safe; one learner thread.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/records.h"
#include "env/metrics.h"
#include "learner/task_scheduler.h"

namespace budvln::learner {

struct PhaseProgress {
  std::string phase;  // "pretrain" or "finetune"
  int updates_done = 0;
  TaskScheduler::Position position;
  int iterations_done = 0;     // DAgger: iterations (collection + retraining) done
  bool has_aggregate = false;  // DAgger: aggregate-<seq>.bin belongs to the state
};

struct RunState {
  uint64_t sequence = 0;                                // increments with every save
  std::vector<std::string> finished;                    // stage names, in the order they finished
  std::map<std::string, env::MeanMetrics> evaluations;  // stage name -> means
  std::optional<PhaseProgress> phase;                   // the phase in progress, if any
  uint64_t version = 0;                                 // last published weights version
  uint64_t env_steps = 0;
  uint64_t next_task_id = 1;
  double wall_seconds = 0;
  size_t metrics_lines = 0;
  double learner_seconds = 0;  // spent in optimizer updates
  // CPU time of the learner process (all its threads: in-process actors
  // included), summed over the processes a resumed run went through.
  double cpu_seconds = 0;
  Status actor_totals;  // what the actors consumed (LearnerLoop::totals())
  // Each actor's counters as last heard (LearnerLoop::last_status()), so an
  // actor that outlives a learner restart is not counted twice.
  std::map<uint64_t, Status> actor_last;

  bool Finished(const std::string& stage) const;
};

// The field lists (core/records.h) state.json is written and read from
// (env/record_json.h).
template <typename F, typename... R>
requires(sizeof...(R) > 0 &&
         (RecordOf<R, PhaseProgress> && ...)) constexpr void ForEachField(F&& f, R&... r) {
  f(Field{"name"}, r.phase...);
  f(Field{"updates_done"}, r.updates_done...);
  f(Field{"position"}, r.position...);
  f(Field{"iterations_done"}, r.iterations_done...);
  f(Field{"has_aggregate"}, r.has_aggregate...);
}

template <typename F, typename... R>
requires(sizeof...(R) > 0 && (RecordOf<R, RunState> && ...)) constexpr void ForEachField(F&& f,
                                                                                         R&... r) {
  f(Field{"sequence"}, r.sequence...);
  f(Field{"finished"}, r.finished...);
  f(Field{"evaluations"}, r.evaluations...);
  f(Field{"phase"}, r.phase...);
  f(Field{"version"}, r.version...);
  f(Field{"env_steps"}, r.env_steps...);
  f(Field{"next_task_id"}, r.next_task_id...);
  f(Field{"wall_seconds"}, r.wall_seconds...);
  f(Field{"metrics_lines"}, r.metrics_lines...);
  f(Field{"learner_seconds"}, r.learner_seconds...);
  f(Field{"cpu_seconds"}, r.cpu_seconds...);
  f(Field{"actors"}, r.actor_totals...);
  f(Field{"actors_last"}, r.actor_last...);
}

// Means as JSON, as metrics.jsonl and state.json write them (the keys of
// MeanMetrics' field list, env/metrics.h: episodes, ne, sr, os, ...).
nlohmann::json MeanMetricsJson(const env::MeanMetrics& m);
// Throws Error naming `source` and the key when one is missing or not a number.
env::MeanMetrics MeanMetricsFromJson(const nlohmann::json& j, const std::string& source);

// The summed actor counters (LearnerLoop::totals()) as JSON: Status's
// counters under their list names (core/records.h): env_steps, episodes,
// rollouts, probe_ends and rejected_samples by name, seconds {render, env,
// inference, transport, wall}, ...
nlohmann::json ActorTotalsJson(const Status& totals);
// Rejected-sample counts as {reason name: count}, every reason.
nlohmann::json RejectedJson(const std::array<uint64_t, kNumRejectReasons>& counts);
// Throws Error naming `source` and the key when a counter is missing.
Status ActorTotalsFromJson(const nlohmann::json& j, const std::string& source);

class RunStateStore {
 public:
  explicit RunStateStore(std::filesystem::path dir);  // <run>/state

  // The committed state, or nullopt when there is none. Throws Error naming
  // the file and field when state.json is unreadable or names missing files.
  std::optional<RunState> Load() const;

  // Commits `state` (its sequence is incremented first) with the serialized
  // files: `base` and, when state->phase is set, `trainer` and `optimizer`,
  // and `aggregate` when state->phase->has_aggregate.
  void Save(RunState* state, const std::string& base, const std::string& trainer,
            const std::string& optimizer, const std::string& aggregate = {});

  std::filesystem::path BaseFile(const RunState& s) const;
  std::filesystem::path TrainerFile(const RunState& s) const;
  std::filesystem::path OptimizerFile(const RunState& s) const;
  std::filesystem::path AggregateFile(const RunState& s) const;

 private:
  std::filesystem::path dir_;
};

}  // namespace budvln::learner
