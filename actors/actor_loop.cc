#include "actors/actor_loop.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>

#include "core/error.h"
#include "core/host.h"
#include "core/log.h"

namespace budvln::actors {

namespace {
using std::chrono::milliseconds;
constexpr milliseconds kPoll{0};
constexpr milliseconds kWriteRetry{200};
constexpr std::chrono::seconds kSilenceWarning{60};

double Seconds(transport::Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

ActorLoop::ActorLoop(const ActorConfig& config, ActorCore* core, transport::Transport* transport,
                     uint64_t actor_id, const RunId& run, Joined joined)
    : config_(config),
      core_(core),
      actor_id_(actor_id),
      run_(run),
      tasks_(transport->MakeReader<Task>(run)),
      weights_(transport->MakeReader<Weights>(run)),
      control_(joined.control ? std::move(joined.control) : transport->MakeReader<Control>(run)),
      rollouts_(transport->MakeWriter<Rollout>(run)),
      status_(transport->MakeWriter<Status>(run)),
      last_heard_(transport::Clock::now()),
      started_(last_heard_) {
  BUDVLN_CHECK(actor_id_ != 0 && run_.valid());
  core_->set_actor_id(actor_id_);
  if (joined.heard.sequence > 0) OnControl(joined.heard);
}

void ActorLoop::Heartbeat(bool force) {
  const auto now = transport::Clock::now();
  const auto interval = std::chrono::duration<double>(config_.heartbeat_seconds);
  if (!force && now - last_heartbeat_ < interval) return;
  last_heartbeat_ = now;
  const ActorCounters& c = core_->counters();
  Status s;
  s.actor_id = actor_id_;
  s.host = HostName();
  s.pid = static_cast<int32_t>(getpid());
  s.slots = draining_ ? 0 : core_->slots();
  s.weights_version = core_->weights_version();
  s.env_steps = c.runners.env_steps;
  s.episodes = c.runners.episodes;
  s.rollouts = sent_;
  s.rejected_samples =
      transport::SumRejected({tasks_->stats(), weights_->stats(), control_->stats()});
  s.wall_seconds = std::chrono::duration<double>(now - started_).count();
  s.oracle_steps = c.runners.oracle_steps;
  s.groups = c.runners.groups;
  s.rectifications = c.runners.rectifications;
  s.probe_ends = c.runners.probe_ends;
  s.seconds_render = c.seconds_render;
  s.seconds_env = c.seconds_env;
  s.seconds_inference = c.seconds_inference;
  s.seconds_transport = seconds_transport_;
  s.weights_latency_seconds = weights_latency_;
  s.weights_skipped = weights_skipped_;
  status_->Write(s, kPoll);  // best effort: a missed heartbeat is repaired by the next
}

void ActorLoop::DrainWeights() {
  // Two buffers that trade places keep their capacity: no allocation (and no
  // page faults) per version once both have held one.
  while (weights_->Take(&incoming_, transport::After(kPoll)) == transport::ReadResult::kOk) {
    last_heard_ = transport::Clock::now();
    if (!have_next_ || incoming_.version > next_weights_.version) {
      // Clocks of two hosts may disagree by more than the latency.
      next_weights_latency_ = std::max(0.0, UnixSeconds() - incoming_.published_at);
      std::swap(incoming_, next_weights_);
      have_next_ = true;
    }
  }
  if (have_next_ && core_->Idle() &&
      (weights_stale_ || next_weights_.version > core_->weights_version())) {
    try {
      const uint64_t installed = core_->weights_version();
      core_->SetWeights(next_weights_);
      // Versions are consecutive; a gap is versions this actor never ran.
      // (After a learner restart versions start again: no gap to count.)
      const uint64_t v = next_weights_.version;
      if (!weights_stale_ && installed > 0 && v > installed + 1) {
        weights_skipped_ += v - installed - 1;
        spdlog::debug("actor {:016x}: weights v{} after v{}: {} version(s) skipped", actor_id_, v,
                      installed, v - installed - 1);
      }
      weights_stale_ = false;
      weights_latency_ = next_weights_latency_;
      Heartbeat(true);  // the learner learns at once that this actor has them
    } catch (const Error& e) {
      spdlog::error("actor {:016x}: {}", actor_id_, e.what());
    }
    have_next_ = false;
  }
}

void ActorLoop::DrainTasks(milliseconds wait) {
  Task t;
  auto deadline = transport::After(wait);
  while (tasks_->Take(&t, deadline) == transport::ReadResult::kOk) {
    last_heard_ = transport::Clock::now();
    if (t.actor_id == 0 || t.actor_id == actor_id_) {
      spdlog::debug("actor {:016x}: task {} (version {})", actor_id_, t.task_id, t.policy_version);
      pending_.push_back(t);
    }
    deadline = transport::After(kPoll);
  }
}

void ActorLoop::DrainControl() {
  Control c;
  while (control_->Take(&c, transport::After(kPoll)) == transport::ReadResult::kOk) {
    if (control_->last_run() == run_) OnControl(c);
  }
}

void ActorLoop::OnControl(const Control& c) {
  last_heard_ = transport::Clock::now();
  if (c.sequence <= control_sequence_) return;
  control_sequence_ = c.sequence;
  if (c.command == ControlCommand::kStop) draining_ = true;
  if (c.command == ControlCommand::kRun && !c.learner.empty() && c.learner != learner_) {
    spdlog::info("actor {:016x}: {} learner {} of run {} ({})", actor_id_,
                 learner_.empty() ? "joined" : "the learner restarted:", c.learner, c.run_name,
                 run_.Short());
    if (!learner_.empty()) {
      // A restarted learner resumes from a checkpoint: its versions may be
      // below ours and its tasks are new. Drop the old learner's queue and
      // start nothing until its weights have arrived.
      weights_->ForgetVersion();
      have_next_ = false;
      pending_.clear();
      weights_stale_ = true;
    }
    learner_ = c.learner;
  }
}

void ActorLoop::WarnIfSilent(const char* waiting_for) {
  const auto now = transport::Clock::now();
  if (now - last_heard_ < kSilenceWarning || now - last_silence_warning_ < kSilenceWarning) return;
  last_silence_warning_ = now;
  spdlog::warn(
      "actor {:016x}: waiting for the learner ({}); nothing from it for {:.0f} s (is it "
      "running on this domain? 'budvln transport probe' lists who is)",
      actor_id_, waiting_for, Seconds(now - last_heard_));
}

bool ActorLoop::Send(const Rollout& r) {
  while (!stop_.load()) {
    switch (rollouts_->Write(r, kWriteRetry)) {
      case transport::WriteResult::kOk:
        ++sent_;
        return true;
      case transport::WriteResult::kTimeout:
        Heartbeat(false);
        WarnIfSilent("taking a rollout");
        continue;  // back-pressure
      case transport::WriteResult::kClosed:
        return false;
      case transport::WriteResult::kTooLarge:
        spdlog::error("actor {:016x}: rollout of task {} exceeds the topic's size limit", actor_id_,
                      r.task_id);
        return false;
    }
  }
  return false;
}

uint64_t ActorLoop::Run() {
  Heartbeat(true);
  std::vector<Rollout> out;
  const auto wait = milliseconds(static_cast<int64_t>(config_.task_wait_seconds * 1000));
  while (!stop_.load()) {
    const auto t0 = transport::Clock::now();
    DrainControl();
    DrainWeights();
    const bool idle = core_->Idle() && pending_.empty();
    // Waiting for work while idle is idle time, not transport time.
    if (!idle) seconds_transport_ += Seconds(transport::Clock::now() - t0);
    DrainTasks(idle ? wait : kPoll);
    if (core_->Idle() && !draining_) WarnIfSilent(pending_.empty() ? "work" : "its weights");
    if (draining_) pending_.clear();
    // Start the tasks whose weights are here, in arrival order.
    while (!weights_stale_ && !pending_.empty() && core_->free_slots() > 0 &&
           pending_.front().policy_version <= core_->weights_version()) {
      core_->Offer(pending_.front());
      pending_.pop_front();
    }
    if (!core_->Idle()) {
      out.clear();
      core_->Tick(&out);
      const auto t1 = transport::Clock::now();
      for (const Rollout& r : out) Send(r);
      seconds_transport_ += Seconds(transport::Clock::now() - t1);
    } else if (draining_) {
      break;
    }
    Heartbeat(false);
  }
  draining_ = true;  // the last heartbeat says: no slots, leaving
  Heartbeat(true);
  return sent_;
}

}  // namespace budvln::actors
