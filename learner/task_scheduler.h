// Hands out tasks to actors and keeps track of them until their rollout
// arrives (docs/design.md: tasks are leased and re-issued if the actor dies).
//
//   Issue(protocol, n)  -> n new tasks over the next episodes of the split,
//                          each leased until now + lease
//   Complete(task_id)   -> true the first time a leased task's result is
//                          accepted; false for duplicates and unknown ids
//   Expired(now)        -> the tasks whose lease ran out, re-leased with
//                          attempt + 1 (the caller sends them again)
//
// Training walks the split in epochs without replacement, in an order shuffled
// by the seed and the epoch number, so the sequence of episodes depends only
// on the seed. Evaluation uses IssueEach(), one task per episode, exactly once.
// A task's RNG seed is derived from the run seed and its task id, so a task
// re-issued after a lease expiry reproduces the same rollout.
//
// Thread safety: not thread-safe; owned by the learner loop.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/records.h"

namespace budvln::learner {

class TaskScheduler {
 public:
  using Clock = std::chrono::steady_clock;

  // `episode_ids`: the episodes of `split` to walk. `lease`: how long an
  // actor may hold a task before it is re-issued.
  TaskScheduler(std::string split, std::vector<int64_t> episode_ids, uint64_t seed,
                Clock::duration lease);

  // The next `count` training tasks (epochs without replacement). `how`
  // says how they run (protocol, temperature, group size, route,
  // observations, DAgger beta); the scheduler fills in the identity (task id,
  // split, episode, seed, attempt) and leases exactly that task, so a
  // re-issued task runs the same way.
  std::vector<Task> Issue(const Task& how, int count, Clock::time_point now);
  // The same with the record's default settings for `protocol`.
  std::vector<Task> Issue(Protocol protocol, int count, Clock::time_point now,
                          float dagger_beta = 0.f);

  // One task for each of the given episodes, in order (evaluation).
  std::vector<Task> IssueEach(const Task& how, const std::vector<int64_t>& episode_ids,
                              Clock::time_point now);
  std::vector<Task> IssueEach(Protocol protocol, const std::vector<int64_t>& episode_ids,
                              Clock::time_point now);

  // Accepts the result of a task once. Returns false for an unknown task id or
  // one already completed (a duplicate from a re-issued lease).
  bool Complete(uint64_t task_id);

  // Leases that ran out by `now`, extended and with attempt + 1.
  std::vector<Task> Expired(Clock::time_point now);
  // The leased task `task_id` re-leased at once with attempt + 1 (its actor
  // is gone); nullopt when it is not leased.
  std::optional<Task> Reissue(uint64_t task_id, Clock::time_point now);

  // Leased tasks whose result has not arrived yet.
  size_t outstanding() const { return leased_.size(); }
  const Task* Find(uint64_t task_id) const;

  // Position in the walk, for checkpoints: restoring it continues the same
  // sequence of episodes and task ids. Outstanding leases are not part of it
  // (a resumed learner re-issues from its last update).
  struct Position {
    uint64_t epoch = 0;
    uint64_t index = 0;  // next episode within the epoch's order
    uint64_t next_task_id = 1;
  };
  Position position() const { return {epoch_, index_, next_task_id_}; }
  void set_position(const Position& p);

  uint64_t epoch() const { return epoch_; }

 private:
  void Shuffle();
  Task Make(const Task& how, int64_t episode_id);

  std::string split_;
  std::vector<int64_t> episodes_;
  std::vector<int64_t> order_;  // this epoch's order
  uint64_t seed_;
  Clock::duration lease_;
  uint64_t epoch_ = 0;
  uint64_t index_ = 0;
  uint64_t next_task_id_ = 1;
  struct Lease {
    Task task;
    Clock::time_point deadline;
  };
  std::map<uint64_t, Lease> leased_;
};

// TaskScheduler::Position's field list (core/records.h), for the run state.
template <typename F, typename... R>
requires(sizeof...(R) > 0 && (RecordOf<R, TaskScheduler::Position> &&
                              ...)) constexpr void ForEachField(F&& f, R&... r) {
  f(Field{"epoch"}, r.epoch...);
  f(Field{"index"}, r.index...);
  f(Field{"next_task_id"}, r.next_task_id...);
}

}  // namespace budvln::learner
