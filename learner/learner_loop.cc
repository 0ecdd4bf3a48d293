#include "learner/learner_loop.h"

#include <algorithm>
#include <deque>

#include "core/error.h"
#include "core/log.h"
#include "model/weights_io.h"

namespace budvln::learner {

namespace {
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
constexpr milliseconds kPoll{0};
constexpr milliseconds kTake{20};
constexpr milliseconds kWriteTimeout{1000};

std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}
}  // namespace

LearnerLoop::LearnerLoop(transport::Transport* transport, const LoopOptions& options)
    : options_(options),
      tasks_(transport->MakeWriter<Task>()),
      weights_(transport->MakeWriter<Weights>()),
      control_(transport->MakeWriter<Control>()),
      rollouts_(transport->MakeReader<Rollout>()),
      status_(transport->MakeReader<Status>()) {}

uint64_t LearnerLoop::bad_samples() const {
  return rollouts_->stats().total_rejected() + status_->stats().total_rejected();
}

void LearnerLoop::Publish(const model::Policy& policy, uint64_t version) {
  Weights w;
  w.version = version;
  w.architecture_hash = policy.params().ArchHash();
  model::PackCanonical(policy.params(), &w.parameters);
  const auto r = weights_->Write(w, kWriteTimeout);
  if (r != transport::WriteResult::kOk) Fail("cannot publish weights version {}", version);
  published_ = version;
  rollouts_->set_max_policy_version(version);
}

void LearnerLoop::PollStatus() {
  Status s;
  const auto now = Clock::now();
  while (status_->Take(&s, transport::After(kPoll)) == transport::ReadResult::kOk) {
    auto [it, fresh] = actors_.try_emplace(s.actor_run_id);
    if (fresh)
      spdlog::info("actor {:016x} joined from {} (pid {}, {} slots)", s.actor_run_id, s.host, s.pid,
                   s.slots);
    it->second.slots = s.slots;
    it->second.weights_version = s.weights_version;
    it->second.env_steps = s.env_steps;
    it->second.last_seen = now;
  }
  for (auto it = actors_.begin(); it != actors_.end();) {
    if (now - it->second.last_seen > Seconds(options_.actor_timeout_seconds)) {
      spdlog::warn("actor {:016x} is gone (no heartbeat for {} s)", it->first,
                   options_.actor_timeout_seconds);
      it = actors_.erase(it);
    } else {
      ++it;
    }
  }
}

bool LearnerLoop::Dispatch(Task* task) {
  LiveActor* best = nullptr;
  uint64_t best_id = 0;
  for (auto& [id, a] : actors_) {
    const int free = a.slots - a.outstanding;
    if (free > 0 && (best == nullptr || free > best->slots - best->outstanding)) {
      best = &a;
      best_id = id;
    }
  }
  if (best == nullptr) return false;
  task->actor_run_id = best_id;
  task->policy_version = published_;
  if (tasks_->Write(*task, kWriteTimeout) != transport::WriteResult::kOk) return false;
  ++best->outstanding;
  assigned_[task->task_id] = best_id;
  return true;
}

std::vector<Rollout> LearnerLoop::Round(std::vector<Task> tasks, TaskScheduler* scheduler,
                                        RolloutInbox* inbox,
                                        const std::function<void(size_t, size_t)>& on_progress) {
  std::map<uint64_t, size_t> index;
  for (size_t i = 0; i < tasks.size(); ++i) index[tasks[i].task_id] = i;
  std::vector<Rollout> out(tasks.size());
  std::vector<bool> have(tasks.size(), false);
  std::deque<Task> unsent(tasks.begin(), tasks.end());
  size_t done = 0;
  auto last_alive = Clock::now();
  Rollout r;
  while (done < tasks.size()) {
    PollStatus();
    if (!actors_.empty()) last_alive = Clock::now();
    if (Clock::now() - last_alive > Seconds(options_.wait_for_actors_seconds)) {
      Fail("no actor has been alive for {} s (start some with 'budvln actor')",
           options_.wait_for_actors_seconds);
    }
    for (const Task& t : scheduler->Expired(Clock::now())) {
      auto a = assigned_.find(t.task_id);
      if (a != assigned_.end()) {
        auto live = actors_.find(a->second);
        if (live != actors_.end()) live->second.outstanding--;
        assigned_.erase(a);
      }
      unsent.push_back(t);
      ++resent_;
    }
    while (!unsent.empty() && Dispatch(&unsent.front())) unsent.pop_front();
    if (rollouts_->Take(&r, transport::After(kTake)) != transport::ReadResult::kOk) continue;
    std::string why;
    const Verdict v = inbox->Offer(r, published_, &why);
    auto a = assigned_.find(r.task_id);
    if (v == Verdict::kAccepted && a != assigned_.end()) {
      auto live = actors_.find(a->second);
      if (live != actors_.end()) live->second.outstanding--;
      assigned_.erase(a);
    }
    if (v == Verdict::kMalformed) spdlog::warn("rollout of task {} rejected: {}", r.task_id, why);
    if (v != Verdict::kAccepted) continue;
    auto it = index.find(r.task_id);
    if (it == index.end() || have[it->second]) continue;  // accepted but from another round
    have[it->second] = true;
    out[it->second] = std::move(r);
    ++done;
    if (on_progress) on_progress(done, tasks.size());
  }
  return out;
}

void LearnerLoop::StopActors() {
  Control c;
  c.sequence = ++control_sequence_;
  c.command = ControlCommand::kStop;
  control_->Write(c, kWriteTimeout);
}

}  // namespace budvln::learner
