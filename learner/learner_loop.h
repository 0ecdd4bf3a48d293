// LearnerLoop: the learner's side of the data flow (docs/design.md), over any
// Transport (DDS or the in-memory twin).
//
//   status   -> ActorRegistry: live actors, their slots, last heartbeat
//   Round(tasks): each task addressed to the live actor with the most free
//               slots, leased; expired leases, and those of an actor that
//               stopped heartbeating, re-sent (to any live actor)
//   rollouts -> RolloutInbox (validated, deduplicated, stale dropped)
//               until every task of the round is answered
//   Update    -> Trainer (one optimizer step), version += 1
//   Publish   -> weights (version, architecture hash, canonical buffer)
//
// The loop serves one run (core/run_id.h): its endpoints are that run's
// (transport.h), so it hears only actors bound to the run, and every
// control message it sends names the run and this learner process.
//
// Rounds are synchronous: the tasks of a round name the published weights
// version, actors start them only with that version, and the learner updates
// once the whole round is in. So a run depends only on its seed and config,
// not on the number of actors, threads or their timing.
//
// Thread safety: one thread runs a LearnerLoop.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/records.h"
#include "learner/rollout_inbox.h"
#include "learner/task_scheduler.h"
#include "model/policy.h"
#include "transport/transport.h"

namespace budvln::learner {

struct LiveActor {
  int slots = 0;
  uint64_t weights_version = 0;
  uint64_t env_steps = 0;
  int outstanding = 0;
  std::chrono::steady_clock::time_point last_seen;
  Status last;                  // its latest heartbeat (counters since it started)
  Status logged;                // the heartbeat LogActors() last reported on
  double steps_per_second = 0;  // env steps between its last two heartbeats
  bool leaving = false;         // announced 0 slots: draining, then gone
};

// What every actor the loop has heard from consumed, summed over their
// heartbeats (actors that left included): env steps, oracle steps, episodes,
// routes, probe endings and seconds by role. Kept in a Status for its fields;
// its identity fields are unused.
using ActorTotals = Status;

// Actor liveness counts only time the learner spends polling: a gap
// between two polls longer than a second (a long update, or the whole
// process stopped and continued: SIGSTOP, a suspended VM) moves every
// actor's deadline and the no-actor clock by the gap, so in-process actors,
// stopped with the learner, are not declared gone the moment it continues.
struct LoopOptions {
  double actor_timeout_seconds = 10;    // no heartbeat for this long: the actor is gone
  double wait_for_actors_seconds = 60;  // a round with no live actor fails after this (0: never)
  double log_actors_seconds = 30;       // LogActors() this often during rounds (0: never)
  double republish_seconds = 5;         // a round without progress re-sends the weights
  // When set and true, Round() throws Interrupted (Ctrl-C). Not owned.
  const std::atomic<bool>* stop_requested = nullptr;
  // The loop's time for heartbeats, leases and the no-actor wait; empty:
  // std::chrono::steady_clock::now. Tests pass a clock they move by hand
  // (a pause of the process is a jump of it). Called on the loop's thread.
  std::function<std::chrono::steady_clock::time_point()> clock;
};

// Round() was interrupted by LoopOptions::stop_requested; nothing of the
// round is returned.
class Interrupted : public Error {
 public:
  Interrupted() : Error("interrupted") {}
};

class LearnerLoop {
 public:
  // `run`: the run's id (valid); `run_name`: its name (run.name), which
  // actors started with `actors.join: NAME` look for.
  LearnerLoop(transport::Transport* transport, const RunId& run, std::string run_name,
              const LoopOptions& options);
  const RunId& run() const { return run_; }

  // Broadcasts the policy's weights as `version` (and keeps a copy, re-sent
  // while a round makes no progress).
  void Publish(const model::Policy& policy, uint64_t version);
  uint64_t published_version() const { return published_; }

  // Sends `tasks` (leases owned by `scheduler`) and returns their accepted
  // rollouts in task order. Re-sends expired leases; stale, duplicate and
  // malformed rollouts are dropped and counted by `inbox`. `on_progress` is
  // called after every accepted rollout (may be empty). Throws Error when no
  // actor is alive for wait_for_actors_seconds.
  std::vector<Rollout> Round(std::vector<Task> tasks, TaskScheduler* scheduler, RolloutInbox* inbox,
                             const std::function<void(size_t done, size_t total)>& on_progress);

  // Tells the run's actors who the learner is (`who`: host, pid, run
  // directory), so actors can say whom they joined; a different `who` of
  // the same run is a restarted learner (--resume). Also what actors not
  // yet bound to a run hear (`budvln actor` without actors.join). Repeated
  // every 2 s while rounds poll, until StopActors(): an actor
  // whose reader matched too late for the first (Fast DDS 2.9 can fail to
  // hand a late data-sharing reader the transient-local history: an actor
  // started with its learner waited for it for good) hears the next.
  void Announce(const std::string& who);
  // Tells every actor to finish and exit.
  void StopActors();
  // Forgets every known actor (they were replaced); new ones announce themselves.
  void ForgetActors() { actors_.clear(); }

  const std::map<uint64_t, LiveActor>& actors() const { return actors_; }
  const ActorTotals& totals() const { return totals_; }
  void set_totals(const ActorTotals& t) { totals_ = t; }  // a resumed run's
  // Each actor's counters as last heard, by run id (actors that left
  // included): what the next heartbeat of each is counted from. A resumed
  // run restores them with the totals.
  const std::map<uint64_t, Status>& last_status() const { return last_status_; }
  void set_last_status(std::map<uint64_t, Status> last) { last_status_ = std::move(last); }
  // One log line per live actor: host, pid, slots, weights lag, steps/s and
  // where its time goes.
  // One info line per actor: its slots, weights, speed, and how its time
  // split between render, env, inference and transport since the previous
  // line (since it started, for the first).
  void LogActors();
  uint64_t resent_tasks() const { return resent_; }
  // Broadcast latencies heard since the last call: one per actor and weights
  // version it installed, from Publish() to that actor's taking them
  // (Status::weights_latency_seconds).
  std::vector<double> TakeWeightsLatencies() { return std::exchange(latencies_, {}); }
  // Samples the learner's own readers (rollouts, status) dropped, by reason.
  transport::RejectCounts bad_samples() const;

 private:
  std::chrono::steady_clock::time_point Now() const;
  // Reads heartbeats and drops actors past their deadline at `now` (and
  // repeats the announcement when it is due: Announce()); returns
  // the gap since the previous poll when it exceeded kUnpolled (every
  // deadline has been moved by it), else zero.
  std::chrono::steady_clock::duration PollStatus(std::chrono::steady_clock::time_point now);
  // Sends the kRun announcement (Announce()), first or repeated, at `now`.
  void SendRun(std::chrono::steady_clock::time_point now);
  uint64_t NextControlSequence();
  void Accumulate(const Status& s);
  bool Dispatch(Task* task);  // false: no actor with a free slot

  // Fills the run's name and this learner into a control message and sends it.
  void SendControl(Control c);

  LoopOptions options_;
  RunId run_;
  std::string run_name_;
  std::string who_;                                        // Announce()'s argument
  std::chrono::steady_clock::time_point last_announce_{};  // Now() of the last kRun
  bool stopped_ = false;                                   // StopActors() was called
  std::unique_ptr<transport::Writer<Task>> tasks_;
  std::unique_ptr<transport::Writer<Weights>> weights_;
  std::unique_ptr<transport::Writer<Control>> control_;
  std::unique_ptr<transport::Reader<Rollout>> rollouts_;
  std::unique_ptr<transport::Reader<Status>> status_;
  std::map<uint64_t, LiveActor> actors_;
  std::map<uint64_t, Status> last_status_;  // by run id, actors that left included
  ActorTotals totals_;
  std::map<uint64_t, uint64_t> assigned_;  // task id -> actor run id
  uint64_t published_ = 0;
  Weights last_weights_;  // what Publish() sent last (its packing buffer too)
  uint64_t resent_ = 0;
  std::vector<double> latencies_;
  uint64_t control_sequence_ = 0;
  std::chrono::steady_clock::time_point last_log_;     // Now() at construction
  std::chrono::steady_clock::time_point last_poll_{};  // none yet
};

}  // namespace budvln::learner
