// LearnerLoop::Round against actors played by the test over the in-memory
// transport, on a clock the test moves (LoopOptions::clock): actor liveness,
// the re-sending of a gone actor's tasks, the no-actor wait, and a pause of
// the whole learner process (a jump of its clock with no poll in between).
#include "learner/learner_loop.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "task_answers.h"
#include "transport/transport.h"

namespace budvln::learner {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

// The loop's clock: starts at a fixed time and moves only when told (or by
// `step` on every reading); counts the readings so a test can wait for the
// loop to look at it. Every reading first runs the `OnRead` hook on the
// reading thread (the loop's): the test actors' heartbeats, so an actor that
// is beating has been heard at every time the loop's clock shows, however
// slowly a loaded host runs the threads.
class TestClock {
 public:
  explicit TestClock(Clock::duration step = {}) : step_(step.count()) {}
  Clock::time_point Read() {
    if (on_read_) on_read_();
    reads_.fetch_add(1);
    return Clock::time_point(Clock::duration(now_.fetch_add(step_) + step_));
  }
  void Jump(Clock::duration d) { now_.fetch_add(d.count()); }
  int64_t reads() const { return reads_.load(); }
  // Set before a loop reads the clock.
  void OnRead(std::function<void()> hook) { on_read_ = std::move(hook); }

 private:
  std::atomic<Clock::rep> now_{Clock::duration(std::chrono::hours(1)).count()};
  Clock::rep step_;
  std::atomic<int64_t> reads_{0};
  std::function<void()> on_read_;
};

// The run of the loops and actors of these tests, and another one.
constexpr RunId kRun{0x11, 0x22};
constexpr RunId kOtherRun{0x33, 0x44};

transport::TransportConfig Memory() {
  transport::TransportConfig c;
  c.backend = "memory";
  c.domain_id = 7;
  return c;
}

// An actor: heartbeats (1 slot) on every reading of the loop's clock while
// `beating` (Beat, from TestClock's hook), and on its own thread calls
// `on_task` with each task addressed to it, answering it when that returns
// true.
class TestActor {
 public:
  using OnTask = std::function<bool(const Task&)>;
  TestActor(transport::Transport* t, uint64_t actor_id, const RunId& run = kRun)
      : actor_id_(actor_id),
        status_(t->MakeWriter<Status>(run)),
        rollouts_(t->MakeWriter<Rollout>(run)),
        tasks_(t->MakeReader<Task>(run)) {}
  ~TestActor() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }

  // One heartbeat, if beating (on the loop's thread only).
  void Beat() {
    if (!beating.load()) return;
    status_sent_.actor_id = actor_id_;
    status_sent_.host = "test";
    status_sent_.pid = 1;
    status_sent_.slots = 1;
    status_sent_.wall_seconds += 0.005;
    status_->Write(status_sent_, milliseconds(100));
  }

  void Start(OnTask on_task = [](const Task&) { return true; }) {
    thread_ = std::thread([this, on_task] {
      Task task;
      while (!stop_.load()) {
        if (tasks_->Take(&task, milliseconds(5)) != transport::ReadResult::kOk) continue;
        if (task.actor_id != actor_id_) continue;
        ++received;
        if (on_task(task))
          rollouts_->Write(testing::GroupAnswer(task, task.policy_version), milliseconds(1000));
      }
    });
  }

  std::atomic<bool> beating{true};
  std::atomic<int> received{0};

 private:
  uint64_t actor_id_;
  std::unique_ptr<transport::Writer<Status>> status_;
  std::unique_ptr<transport::Writer<Rollout>> rollouts_;
  std::unique_ptr<transport::Reader<Task>> tasks_;
  Status status_sent_;  // the last heartbeat (Beat's thread only)
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct LoopFixture {
  explicit LoopFixture(TestClock* clock, double wait_for_actors = 2)
      : transport(transport::Transport::Create(Memory(), "learner")),
        scheduler("train", {1, 2, 3, 4}, 1, seconds(600)),
        inbox(InboxConfig{}, &scheduler) {
    options.actor_timeout_seconds = 1;
    options.wait_for_actors_seconds = wait_for_actors;
    options.log_actors_seconds = 0;
    options.clock = [clock] { return clock->Read(); };
  }
  std::vector<Task> Tasks(TestClock* clock, int n) {
    Task how;
    how.protocol = Protocol::kGro;
    how.observations = ObsKind::kFeatures;  // what GroupAnswer carries
    return scheduler.Issue(how, n, clock->Read());
  }
  std::unique_ptr<transport::Transport> transport;
  TaskScheduler scheduler;
  RolloutInbox inbox;
  LoopOptions options;
};

// The learner process is stopped for 5 s (timeout 1 s, no-actor wait 2 s)
// between handing out a task and its answer, the actor too (no heartbeat
// between): when it continues, the gap is not held against the actor. The
// answer waits until the loop has read its clock twice after the jump, so
// the jump is judged before the round can end. (Checked to fail, the
// actor gone and the task re-sent, without the loop moving its deadlines
// by such a gap.)
TEST(LearnerLoopTest, APauseOfTheWholeProcessLosesNoActor) {
  TestClock clock;
  LoopFixture f(&clock);
  LearnerLoop loop(f.transport.get(), kRun, "test", f.options);
  TestActor actor(f.transport.get(), 0xA);
  clock.OnRead([&] { actor.Beat(); });
  actor.Start([&](const Task&) {
    actor.beating.store(false);
    const int64_t seen = clock.reads();
    clock.Jump(seconds(5));
    // (At most 10 s: a loop that failed the round reads it no more.)
    for (int i = 0; i < 10000 && clock.reads() < seen + 2; ++i) {
      std::this_thread::sleep_for(milliseconds(1));
    }
    return true;
  });
  const auto tasks = f.Tasks(&clock, 1);
  const auto out = loop.Round(tasks, &f.scheduler, &f.inbox, {});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].task_id, tasks[0].task_id);
  EXPECT_EQ(loop.resent_tasks(), 0u);
  EXPECT_EQ(loop.actors().count(0xA), 1u);
  EXPECT_EQ(actor.received.load(), 1);
}

// Time that passes while the loop polls (50 ms of its clock per reading:
// no gap of a second) counts: the actor that took the task and fell silent
// is gone after its timeout, the task goes to the other actor (heartbeating
// only from then on, so the first one got the task), and the round ends
// with that actor's answer. The heartbeats keep to the loop's clock, so the
// outcome does not depend on how fast the threads run.
TEST(LearnerLoopTest, TheTaskOfAnActorThatFellSilentGoesToAnother) {
  TestClock clock(milliseconds(50));
  LoopFixture f(&clock, /*wait_for_actors=*/30);
  LearnerLoop loop(f.transport.get(), kRun, "test", f.options);
  TestActor silent(f.transport.get(), 0xA), other(f.transport.get(), 0xB);
  other.beating.store(false);
  clock.OnRead([&] {
    silent.Beat();
    other.Beat();
  });
  silent.Start([&](const Task&) {
    silent.beating.store(false);
    other.beating.store(true);
    return false;  // never answers
  });
  other.Start();
  const auto tasks = f.Tasks(&clock, 1);
  const auto out = loop.Round(tasks, &f.scheduler, &f.inbox, {});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].task_id, tasks[0].task_id);
  EXPECT_EQ(out[0].actor_id, 0xBu);
  EXPECT_EQ(loop.resent_tasks(), 1u);
  EXPECT_EQ(loop.actors().count(0xA), 0u);
  EXPECT_EQ(loop.actors().count(0xB), 1u);
  EXPECT_EQ(silent.received.load(), 1);
  EXPECT_EQ(other.received.load(), 1);
}

// With no actor alive for wait_for_actors_seconds of the loop's clock, the
// round fails with a message that says what to do.
TEST(LearnerLoopTest, ARoundWithoutActorsFailsAfterTheWait) {
  TestClock clock(milliseconds(50));
  LoopFixture f(&clock, /*wait_for_actors=*/2);
  LearnerLoop loop(f.transport.get(), kRun, "test", f.options);
  try {
    loop.Round(f.Tasks(&clock, 1), &f.scheduler, &f.inbox, {});
    FAIL() << "the round returned without any actor";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no actor has been alive for 2 s"), std::string::npos)
        << e.what();
  }
}

// Two loops of different runs on one domain: each hears only its own run's
// actor (heartbeats, rollouts), so each round is answered by its own actor
// only, and neither lists the other's. A heartbeat stamped with the other
// run in this run's partition is counted as foreign, not an actor.
TEST(LearnerLoopTest, ALoopHearsOnlyTheActorsOfItsRun) {
  TestClock clock(milliseconds(1));
  LoopFixture f(&clock);
  LoopFixture g(&clock);  // the other run's scheduler and inbox, same domain
  LearnerLoop mine(f.transport.get(), kRun, "mine", f.options);
  LearnerLoop theirs(g.transport.get(), kOtherRun, "theirs", g.options);
  TestActor my_actor(f.transport.get(), 5, kRun);
  TestActor their_actor(g.transport.get(), 6, kOtherRun);
  clock.OnRead([&] {
    my_actor.Beat();
    their_actor.Beat();
  });
  transport::Writer<Status> intruder(
      f.transport->link().OpenWriter(transport::Topic::kStatus, transport::RunPartition(kRun)),
      kOtherRun);
  Status fake;
  fake.actor_id = 7;
  fake.slots = 4;
  ASSERT_EQ(intruder.Write(fake, milliseconds(100)), transport::WriteResult::kOk);
  my_actor.Start();
  their_actor.Start();
  EXPECT_EQ(mine.Round(f.Tasks(&clock, 3), &f.scheduler, &f.inbox, {}).size(), 3u);
  EXPECT_EQ(theirs.Round(g.Tasks(&clock, 2), &g.scheduler, &g.inbox, {}).size(), 2u);
  EXPECT_EQ(my_actor.received.load(), 3);
  EXPECT_EQ(their_actor.received.load(), 2);
  ASSERT_EQ(mine.actors().size(), 1u);
  EXPECT_EQ(mine.actors().begin()->first, 5u);
  ASSERT_EQ(theirs.actors().size(), 1u);
  EXPECT_EQ(theirs.actors().begin()->first, 6u);
  EXPECT_EQ(mine.bad_samples()[static_cast<int>(transport::RejectReason::kForeignRun)], 1u);
}

}  // namespace
}  // namespace budvln::learner
