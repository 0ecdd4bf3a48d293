#include "learner/task_scheduler.h"

#include "core/error.h"
#include "core/rng.h"

namespace budvln::learner {

TaskScheduler::TaskScheduler(std::string split, std::vector<int64_t> episode_ids, uint64_t seed,
                             Clock::duration lease)
    : split_(std::move(split)), episodes_(std::move(episode_ids)), seed_(seed), lease_(lease) {
  BUDVLN_CHECK(!episodes_.empty()) << "split '" << split_ << "' has no episodes";
  Shuffle();
}

void TaskScheduler::Shuffle() {
  order_ = episodes_;
  Rng rng = Rng::Stream(seed_, "scheduler.epoch", epoch_);
  rng.Shuffle(order_.begin(), order_.end());
}

void TaskScheduler::set_position(const Position& p) {
  epoch_ = p.epoch;
  index_ = p.index;
  next_task_id_ = p.next_task_id;
  leased_.clear();
  Shuffle();
  BUDVLN_CHECK_LE(index_, order_.size());
}

Task TaskScheduler::Make(const Task& how, int64_t episode_id) {
  Task t = how;
  t.task_id = next_task_id_++;
  t.split = split_;
  t.episode_id = episode_id;
  t.seed = MixSeed(seed_, t.task_id);
  t.attempt = 0;
  t.policy_version = 0;
  t.actor_id = 0;
  return t;
}

std::vector<Task> TaskScheduler::Issue(Protocol protocol, int count, Clock::time_point now,
                                       float dagger_beta) {
  Task how;
  how.protocol = protocol;
  how.dagger_beta = dagger_beta;
  return Issue(how, count, now);
}

std::vector<Task> TaskScheduler::IssueEach(Protocol protocol,
                                           const std::vector<int64_t>& episode_ids,
                                           Clock::time_point now) {
  Task how;
  how.protocol = protocol;
  return IssueEach(how, episode_ids, now);
}

std::vector<Task> TaskScheduler::Issue(const Task& how, int count, Clock::time_point now) {
  std::vector<Task> out;
  out.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    if (index_ == order_.size()) {
      ++epoch_;
      index_ = 0;
      Shuffle();
    }
    out.push_back(Make(how, order_[index_++]));
    leased_[out.back().task_id] = Lease{out.back(), now + lease_};
  }
  return out;
}

std::vector<Task> TaskScheduler::IssueEach(const Task& how, const std::vector<int64_t>& episode_ids,
                                           Clock::time_point now) {
  std::vector<Task> out;
  out.reserve(episode_ids.size());
  for (int64_t id : episode_ids) {
    out.push_back(Make(how, id));
    leased_[out.back().task_id] = Lease{out.back(), now + lease_};
  }
  return out;
}

bool TaskScheduler::Complete(uint64_t task_id) { return leased_.erase(task_id) == 1; }

const Task* TaskScheduler::Find(uint64_t task_id) const {
  auto it = leased_.find(task_id);
  return it == leased_.end() ? nullptr : &it->second.task;
}

std::optional<Task> TaskScheduler::Reissue(uint64_t task_id, Clock::time_point now) {
  auto it = leased_.find(task_id);
  if (it == leased_.end()) return std::nullopt;
  ++it->second.task.attempt;
  it->second.deadline = now + lease_;
  return it->second.task;
}

std::vector<Task> TaskScheduler::Expired(Clock::time_point now) {
  std::vector<Task> out;
  for (auto& [id, lease] : leased_) {
    if (lease.deadline <= now) {
      ++lease.task.attempt;
      lease.deadline = now + lease_;
      out.push_back(lease.task);
    }
  }
  return out;
}

}  // namespace budvln::learner
