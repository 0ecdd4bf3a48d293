#include "learner/learner_loop.h"

#include <algorithm>
#include <deque>
#include <type_traits>
#include <utility>

#include "core/error.h"
#include "core/host.h"
#include "core/log.h"
#include "model/weights_io.h"

namespace budvln::learner {

namespace {
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
constexpr milliseconds kPoll{0};
constexpr milliseconds kTake{20};
constexpr milliseconds kWriteTimeout{1000};
// Polls inside a round are tens of milliseconds apart; a longer gap is time
// the learner was busy elsewhere or not running at all (LoopOptions).
constexpr milliseconds kUnpolled{1000};
constexpr milliseconds kAnnounceEvery{2000};  // header: Announce()

std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}
}  // namespace

LearnerLoop::LearnerLoop(transport::Transport* transport, const RunId& run, std::string run_name,
                         const LoopOptions& options)
    : options_(options),
      run_(run),
      run_name_(std::move(run_name)),
      tasks_(transport->MakeWriter<Task>(run)),
      weights_(transport->MakeWriter<Weights>(run)),
      control_(transport->MakeWriter<Control>(run)),
      rollouts_(transport->MakeReader<Rollout>(run)),
      status_(transport->MakeReader<Status>(run)),
      last_log_(Now()) {}

Clock::time_point LearnerLoop::Now() const {
  return options_.clock ? options_.clock() : Clock::now();
}

transport::RejectCounts LearnerLoop::bad_samples() const {
  return transport::SumRejected({rollouts_->stats(), status_->stats()});
}

void LearnerLoop::Publish(const model::Policy& policy, uint64_t version) {
  // Packed into the last message's buffer: no fresh allocation per version.
  Weights& w = last_weights_;
  w.version = version;
  w.architecture_hash = policy.params().ArchHash();
  model::PackCanonical(policy.params(), &w.parameters);
  w.published_at = UnixSeconds();
  const auto r = weights_->Write(w, kWriteTimeout);
  if (r != transport::WriteResult::kOk) Fail("cannot publish weights version {}", version);
  published_ = version;
  rollouts_->set_max_policy_version(version);
}

Clock::duration LearnerLoop::PollStatus(Clock::time_point now) {
  Status s;
  Clock::duration unpolled{0};
  if (last_poll_ != Clock::time_point{} && now - last_poll_ > kUnpolled) {
    unpolled = now - last_poll_;
    for (auto& [id, a] : actors_) a.last_seen += unpolled;
  }
  last_poll_ = now;
  if (!who_.empty() && !stopped_ && now - last_announce_ > kAnnounceEvery) SendRun(now);
  while (status_->Take(&s, transport::After(kPoll)) == transport::ReadResult::kOk) {
    Accumulate(s);
    auto found = actors_.find(s.actor_id);
    if (found == actors_.end()) {
      if (s.slots == 0) continue;  // a leaving (or forgotten) actor's last words
      found = actors_.try_emplace(s.actor_id).first;
      spdlog::info("actor {:016x} joined from {} (pid {}, {} slots)", s.actor_id, s.host, s.pid,
                   s.slots);
    }
    LiveActor& a = found->second;
    if (a.last.wall_seconds > 0 && s.wall_seconds > a.last.wall_seconds) {
      a.steps_per_second =
          double(s.env_steps - a.last.env_steps) / (s.wall_seconds - a.last.wall_seconds);
    }
    if (s.weights_version > a.weights_version && s.weights_latency_seconds > 0) {
      latencies_.push_back(s.weights_latency_seconds);
    }
    a.slots = s.slots;
    a.weights_version = s.weights_version;
    a.env_steps = s.env_steps;
    a.last_seen = now;
    a.leaving = s.slots == 0;
    a.last = s;
  }
  for (auto it = actors_.begin(); it != actors_.end();) {
    if (now - it->second.last_seen > Seconds(options_.actor_timeout_seconds)) {
      if (it->second.leaving) {
        spdlog::info("actor {:016x} left", it->first);
      } else {
        spdlog::warn("actor {:016x} is gone (no heartbeat for {} s)", it->first,
                     options_.actor_timeout_seconds);
      }
      it = actors_.erase(it);
    } else {
      ++it;
    }
  }
  return unpolled;
}

namespace {

// total += now - before where a counter grew (elementwise for arrays).
template <typename T>
void AddIncrease(const T& now, const T& before, T* total) {
  if constexpr (std::is_arithmetic_v<T>) {
    if (now > before) *total += now - before;
  } else if constexpr (requires { std::tuple_size<T>::value; }) {
    for (size_t i = 0; i < now.size(); ++i) AddIncrease(now[i], before[i], &(*total)[i]);
  }
}

}  // namespace

void LearnerLoop::Accumulate(const Status& s) {
  Status& prev = last_status_[s.actor_id];
  // Heartbeats of one actor carry non-decreasing counters; an older sample
  // arriving late adds nothing.
  ForEachField(
      [](const Field& f, const auto& now, const auto& before, auto& total) {
        if (f.counter) AddIncrease(now, before, &total);
      },
      s, std::as_const(prev), totals_);
  if (s.wall_seconds >= prev.wall_seconds) prev = s;
}

void LearnerLoop::LogActors() {
  for (auto& [id, a] : actors_) {
    const Status& s = a.last;
    // The shares of the interval since the previous line, so that a phase's
    // split (pretraining renders, fine-tuning also infers) is not averaged
    // with the phases before it.
    const Status& p = a.logged;
    const double render = s.seconds_render - p.seconds_render, env = s.seconds_env - p.seconds_env;
    const double inference = s.seconds_inference - p.seconds_inference;
    const double transport = s.seconds_transport - p.seconds_transport;
    const double busy = render + env + inference + transport;
    auto share = [&](double v) { return busy > 0 ? 100.0 * v / busy : 0.0; };
    spdlog::info(
        "actor {:016x} {} pid {}: {} slots, weights v{} (lag {}), {:.0f} steps/s, {} steps, {} "
        "rollouts; time since the last line: render {:.0f}% env {:.0f}% inference {:.0f}% "
        "transport {:.0f}%",
        id, s.host, s.pid, a.slots, a.weights_version,
        published_ > a.weights_version ? published_ - a.weights_version : 0, a.steps_per_second,
        s.env_steps, s.rollouts, share(render), share(env), share(inference), share(transport));
    a.logged = s;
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
  task->actor_id = best_id;
  task->policy_version = published_;
  if (tasks_->Write(*task, kWriteTimeout) != transport::WriteResult::kOk) {
    spdlog::debug("task {} not written (back-pressure)", task->task_id);
    return false;
  }
  spdlog::debug("task {} (attempt {}) -> actor {:016x}", task->task_id, task->attempt, best_id);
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
  auto last_alive = Now();
  auto last_progress = last_alive;
  Rollout r;
  while (done < tasks.size()) {
    if (options_.stop_requested && options_.stop_requested->load()) throw Interrupted();
    // One reading of the clock per pass: a pause that falls anywhere in a
    // pass is seen by the next pass's poll, before any deadline is judged.
    const auto now = Now();
    // Of a gap in polling, only what came after last_alive was counted.
    const auto unpolled = PollStatus(now);
    last_alive += std::min(unpolled, now - last_alive);
    // Tasks held by actors that are gone go out again now, not at lease end.
    for (auto a = assigned_.begin(); a != assigned_.end();) {
      if (actors_.count(a->second) != 0) {
        ++a;
        continue;
      }
      if (auto t = scheduler->Reissue(a->first, now)) {
        unsent.push_back(*t);
        ++resent_;
      }
      a = assigned_.erase(a);
    }
    if (!actors_.empty()) last_alive = now;
    if (options_.wait_for_actors_seconds > 0 &&
        now - last_alive > Seconds(options_.wait_for_actors_seconds)) {
      Fail("no actor has been alive for {} s (start some with 'budvln actor')",
           options_.wait_for_actors_seconds);
    }
    if (options_.log_actors_seconds > 0 && now - last_log_ > Seconds(options_.log_actors_seconds)) {
      last_log_ = now;
      if (actors_.empty()) {
        spdlog::info("waiting for actors ({} of {} rollouts of this round in)", done, tasks.size());
      } else {
        LogActors();
      }
    }
    for (const Task& t : scheduler->Expired(now)) {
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
    // A round that makes no progress re-sends the weights: an actor that
    // missed them (it joined during a learner restart) can then start.
    if (now - last_progress > Seconds(options_.republish_seconds) && published_ > 0) {
      weights_->Write(last_weights_, kWriteTimeout);
      last_progress = now;
    }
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
    spdlog::debug("rollout of task {} from actor {:016x}: {}", r.task_id, r.actor_id,
                  VerdictName(v));
    if (v != Verdict::kAccepted) continue;
    auto it = index.find(r.task_id);
    if (it == index.end() || have[it->second]) continue;  // accepted but from another round
    have[it->second] = true;
    out[it->second] = std::move(r);
    ++done;
    last_progress = now;
    if (on_progress) on_progress(done, tasks.size());
  }
  return out;
}

uint64_t LearnerLoop::NextControlSequence() {
  // Wall-clock microseconds, so a restarted learner's commands still count
  // as new for actors that kept running.
  const auto now = std::chrono::duration_cast<std::chrono::microseconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count();
  control_sequence_ = std::max<uint64_t>(control_sequence_ + 1, static_cast<uint64_t>(now));
  return control_sequence_;
}

void LearnerLoop::SendControl(Control c) {
  c.sequence = NextControlSequence();
  c.run_name = run_name_;
  c.learner = who_;
  control_->Write(c, kWriteTimeout);
}

void LearnerLoop::Announce(const std::string& who) {
  who_ = who;
  SendRun(Now());
}

void LearnerLoop::SendRun(Clock::time_point now) {
  last_announce_ = now;
  Control c;
  c.command = ControlCommand::kRun;
  SendControl(c);
}

void LearnerLoop::StopActors() {
  stopped_ = true;  // no kRun after the stop
  Control c;
  c.command = ControlCommand::kStop;
  SendControl(c);
  // The learner usually exits next: make sure the command has left.
  if (!control_->Flush(transport::After(kWriteTimeout))) {
    spdlog::warn("the stop command may not have reached every actor");
  }
}

}  // namespace budvln::learner
