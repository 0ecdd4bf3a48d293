// ActorLoop: an ActorCore connected to the topics of one run (the data flow
// of docs/design.md). The loop is bound to that run for good: its endpoints
// are the run's (transport.h), so it never hears another run's tasks,
// weights or control, and another run's stop does not stop it.
//
//   weights  -> newest version kept; applied only while the core is idle, so
//               every rollout comes from one version
//   tasks    -> those addressed to this actor (or to anyone) wait in a queue
//               until the weights they name have arrived, then fill free slots
//   control  -> kStop: finish the running tasks, send their rollouts, return;
//               kRun: the run's learner announcing itself (logged: whom we
//               joined); another learner process of the same run is that
//               learner restarted (--resume): the queue is dropped and tasks
//               wait for the restarted learner's weights
//   Tick()   -> rollouts written (retried while the topic applies back-pressure)
//   status   <- heartbeat every actors.heartbeat_seconds: actor id, slots,
//               weights version, counters; the last one, on leaving, has
//               zero slots so the learner stops sending it tasks at once
//   silence  -> a warning every minute in which nothing came from the
//               learner while the actor waited for work, or a rollout waited
//               for the learner to take it (a stalled link shows in the log)
//
// Shutdown order: a kStop control -> the loop finishes its running tasks,
// sends their rollouts and returns from Run(); Stop() -> Run() returns after
// the current tick without finishing or sending anything more (its tasks are
// re-issued by the learner). The caller then closes and destroys the
// endpoints (transport.h).
//
// Thread safety: Run() on one thread; Stop() from any thread.
#pragma once

#include <atomic>
#include <deque>
#include <memory>
#include <string>

#include "actors/actor_config.h"
#include "actors/actor_core.h"
#include "transport/transport.h"

namespace budvln::actors {

class ActorLoop {
 public:
  // `actor_id`: this actor's identity within the run (fresh and random per
  // start, non-zero); `run`: the run it serves (valid).
  //
  // `joined`, when the run was chosen by hearing its learner: the control
  // reader that heard it (of that run or of every run) and what it heard.
  // The loop reads control through it from then on, so nothing the learner
  // says after that is missed: a reader made here could match only after a
  // learner that stopped at once had exited, and its stop would never come.
  // Other runs' messages on it are skipped.
  struct Joined {
    std::unique_ptr<transport::Reader<Control>> control;
    Control heard;
  };
  ActorLoop(const ActorConfig& config, ActorCore* core, transport::Transport* transport,
            uint64_t actor_id, const RunId& run, Joined joined = {});

  // Serves until Stop() or a kStop control message; returns the rollouts sent.
  uint64_t Run();
  void Stop() { stop_.store(true); }

  uint64_t actor_id() const { return actor_id_; }
  const RunId& run() const { return run_; }

 private:
  void Heartbeat(bool force);
  void DrainWeights();
  void DrainTasks(std::chrono::milliseconds wait);
  void DrainControl();
  void OnControl(const Control& c);
  bool Send(const Rollout& r);
  void WarnIfSilent(const char* waiting_for);

  ActorConfig config_;
  ActorCore* core_;
  uint64_t actor_id_;
  RunId run_;
  std::unique_ptr<transport::Reader<Task>> tasks_;
  std::unique_ptr<transport::Reader<Weights>> weights_;
  std::unique_ptr<transport::Reader<Control>> control_;
  std::unique_ptr<transport::Writer<Rollout>> rollouts_;
  std::unique_ptr<transport::Writer<Status>> status_;
  std::deque<Task> pending_;
  Weights incoming_;      // decoding buffer of the weights reader
  Weights next_weights_;  // newest received, not yet applied (if have_next_)
  bool have_next_ = false;
  double next_weights_latency_ = 0;  // its publish -> take time
  double weights_latency_ = 0;       // that of the weights the core runs
  uint64_t weights_skipped_ = 0;     // published versions never installed
  std::atomic<bool> stop_{false};
  bool draining_ = false;  // a kStop arrived: no new tasks
  uint64_t control_sequence_ = 0;
  std::string learner_;         // who the run's learner said it is (kRun control)
  bool weights_stale_ = false;  // the core's weights are a previous learner's
  uint64_t sent_ = 0;
  transport::Clock::time_point last_heartbeat_{};
  transport::Clock::time_point last_heard_;  // a task, weights or command arrived
  transport::Clock::time_point last_silence_warning_{};
  transport::Clock::time_point started_;
  double seconds_transport_ = 0;  // taking tasks, weights, control; writing rollouts
};

}  // namespace budvln::actors
