#include "learner/task_scheduler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace budvln::learner {
namespace {

using Clock = TaskScheduler::Clock;
using std::chrono::seconds;

std::vector<int64_t> Ids(int n) {
  std::vector<int64_t> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<size_t>(i)] = 100 + i;
  return v;
}

TEST(TaskSchedulerTest, EpochsWithoutReplacement) {
  TaskScheduler s("train", Ids(10), 7, seconds(30));
  const auto now = Clock::now();
  for (int epoch = 0; epoch < 3; ++epoch) {
    std::set<int64_t> seen;
    for (const Task& t : s.Issue(Protocol::kGro, 10, now)) {
      EXPECT_TRUE(seen.insert(t.episode_id).second) << "episode repeated within an epoch";
      EXPECT_EQ(t.split, "train");
      EXPECT_EQ(t.protocol, Protocol::kGro);
    }
    EXPECT_EQ(seen.size(), 10u);
  }
  EXPECT_EQ(s.epoch(), 2u);
}

TEST(TaskSchedulerTest, OrderDependsOnlyOnTheSeed) {
  const auto now = Clock::now();
  TaskScheduler a("train", Ids(20), 7, seconds(30)), b("train", Ids(20), 7, seconds(1)),
      c("train", Ids(20), 8, seconds(30));
  std::vector<int64_t> ea, eb, ec;
  for (int i = 0; i < 5; ++i) {  // uneven batch sizes cross epoch boundaries
    for (const Task& t : a.Issue(Protocol::kGro, 7, now)) ea.push_back(t.episode_id);
  }
  for (int i = 0; i < 7; ++i) {
    for (const Task& t : b.Issue(Protocol::kGro, 5, now)) eb.push_back(t.episode_id);
  }
  for (const Task& t : c.Issue(Protocol::kGro, 35, now)) ec.push_back(t.episode_id);
  EXPECT_EQ(ea, eb);
  EXPECT_NE(ea, ec);
  // The first epoch is a shuffle, not the file order.
  EXPECT_FALSE(std::is_sorted(ea.begin(), ea.begin() + 20));
}

TEST(TaskSchedulerTest, CompleteCountsOnce) {
  TaskScheduler s("train", Ids(4), 1, seconds(30));
  const auto tasks = s.Issue(Protocol::kDemo, 3, Clock::now());
  EXPECT_EQ(s.outstanding(), 3u);
  EXPECT_TRUE(s.Complete(tasks[1].task_id));
  EXPECT_FALSE(s.Complete(tasks[1].task_id));  // duplicate
  EXPECT_FALSE(s.Complete(999));               // unknown
  EXPECT_EQ(s.outstanding(), 2u);
}

TEST(TaskSchedulerTest, ExpiredLeasesAreReissuedWithTheSameSeed) {
  TaskScheduler s("train", Ids(4), 1, seconds(10));
  const auto t0 = Clock::now();
  const auto tasks = s.Issue(Protocol::kGro, 2, t0);
  EXPECT_TRUE(s.Expired(t0 + seconds(5)).empty());
  s.Complete(tasks[0].task_id);
  const auto again = s.Expired(t0 + seconds(11));
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].task_id, tasks[1].task_id);
  EXPECT_EQ(again[0].seed, tasks[1].seed);
  EXPECT_EQ(again[0].attempt, 1u);
  EXPECT_TRUE(s.Expired(t0 + seconds(12)).empty());  // the new lease runs
  EXPECT_TRUE(s.Complete(tasks[1].task_id));
  EXPECT_TRUE(s.Expired(t0 + seconds(100)).empty());
}

TEST(TaskSchedulerTest, AReissuedTaskRunsExactlyAsFirstIssued) {
  // The settings of how a task runs are part of its lease: an expired or
  // re-issued task keeps them (a greedy evaluation stays greedy).
  TaskScheduler s("val_unseen", Ids(4), 1, seconds(10));
  Task how;
  how.protocol = Protocol::kGro;
  how.temperature = 0.f;
  how.group_size = 3;
  how.route = GroRoute::kNeverGroup;
  how.observations = ObsKind::kFeatures;
  how.dagger_beta = 0.25f;
  how.actor_id = 99;  // identity fields of the prototype are ignored
  const auto t0 = Clock::now();
  const auto tasks = s.Issue(how, 2, t0);
  const auto each = s.IssueEach(how, {Ids(4)[3]}, t0);
  const auto expired = s.Expired(t0 + seconds(11));
  const auto reissued = s.Reissue(tasks[0].task_id, t0 + seconds(11));
  ASSERT_EQ(expired.size(), 3u);
  ASSERT_TRUE(reissued.has_value());
  std::vector<Task> all = expired;
  all.push_back(*reissued);
  all.insert(all.end(), tasks.begin(), tasks.end());
  all.push_back(each[0]);
  for (const Task& t : all) {
    EXPECT_EQ(t.protocol, Protocol::kGro);
    EXPECT_EQ(t.temperature, 0.f);
    EXPECT_EQ(t.group_size, 3);
    EXPECT_EQ(t.route, GroRoute::kNeverGroup);
    EXPECT_EQ(t.observations, ObsKind::kFeatures);
    EXPECT_EQ(t.dagger_beta, 0.25f);
    EXPECT_EQ(t.actor_id, 0u);
    EXPECT_EQ(t.split, "val_unseen");
  }
  EXPECT_EQ(reissued->attempt, 2u);  // expired once, then re-issued
}

TEST(TaskSchedulerTest, IssueEachCoversEveryEpisodeOnce) {
  TaskScheduler s("val_unseen", Ids(5), 3, seconds(10));
  const auto ids = Ids(5);
  const auto tasks = s.IssueEach(Protocol::kEval, ids, Clock::now());
  ASSERT_EQ(tasks.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(tasks[i].episode_id, ids[i]);
  std::set<uint64_t> task_ids;
  for (const auto& t : tasks) task_ids.insert(t.task_id);
  EXPECT_EQ(task_ids.size(), 5u);
}

TEST(TaskSchedulerTest, PositionRestoresTheWalk) {
  const auto now = Clock::now();
  TaskScheduler a("train", Ids(9), 5, seconds(10));
  a.Issue(Protocol::kGro, 13, now);
  const auto pos = a.position();
  const auto next_a = a.Issue(Protocol::kGro, 8, now);
  TaskScheduler b("train", Ids(9), 5, seconds(10));
  b.set_position(pos);
  const auto next_b = b.Issue(Protocol::kGro, 8, now);
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(next_a[i].episode_id, next_b[i].episode_id);
    EXPECT_EQ(next_a[i].task_id, next_b[i].task_id);
    EXPECT_EQ(next_a[i].seed, next_b[i].seed);
  }
}

}  // namespace
}  // namespace budvln::learner
