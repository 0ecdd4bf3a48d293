// ActorLoop over the in-memory transport: what its heartbeats say about the
// samples it dropped and the weight versions it never ran, that an actor
// bound to one run never takes another run's tasks, weights or stop, and
// that one joined through the reader that heard its learner hears its stop.
#include "actors/actor_loop.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "actor_core_fixture.h"
#include "model/weights_io.h"
#include "transport/codec.h"

namespace budvln::actors {
namespace {

using std::chrono::milliseconds;
using transport::RejectReason;

// The run the actor of these tests serves, and another run on its domain.
constexpr RunId kRun{0x51, 0x52};
constexpr RunId kOtherRun{0x61, 0x62};

class ActorLoopTest : public ActorCoreTest {
 protected:
  ActorLoopTest() {
    transport::TransportConfig tc;
    tc.backend = "memory";
    tc.domain_id = 7;
    transport_ = transport::Transport::Create(tc, "test");
    weights_ = transport_->MakeWriter<Weights>(kRun);
    status_ = transport_->MakeReader<Status>(kRun);
    core_ = Make(2, &one_);
    config_.heartbeat_seconds = 0.01;
    config_.task_wait_seconds = 0.01;
    loop_ = std::make_unique<ActorLoop>(config_, core_.get(), transport_.get(), 42, kRun);
    thread_ = std::thread([this] { loop_->Run(); });
  }
  ~ActorLoopTest() override {
    loop_->Stop();
    thread_.join();
  }

  Weights Version(uint64_t v) {
    Weights w;
    w.version = v;
    w.architecture_hash = core_->policy().params().ArchHash();
    model::PackCanonical(core_->policy().params(), &w.parameters);
    w.published_at = 1.0;
    return w;
  }

  // The first heartbeat for which `done` holds (fails the test after 20 s).
  template <typename F>
  Status WaitForStatus(F done) {
    Status s;
    const auto deadline = transport::After(std::chrono::seconds(20));
    while (transport::Clock::now() < deadline) {
      if (status_->Take(&s, milliseconds(100)) == transport::ReadResult::kOk && done(s)) return s;
    }
    ADD_FAILURE() << "no such heartbeat within 20 s";
    return s;
  }

  ActorConfig config_;
  std::unique_ptr<transport::Transport> transport_;
  std::unique_ptr<transport::Writer<Weights>> weights_;
  std::unique_ptr<transport::Reader<Status>> status_;
  std::unique_ptr<ActorCore> core_;
  std::unique_ptr<ActorLoop> loop_;
  std::thread thread_;
};

TEST_F(ActorLoopTest, HeartbeatsCountDroppedSamplesByReason) {
  ASSERT_TRUE(weights_->WaitForReaders(1, transport::After(std::chrono::seconds(10))));
  Weights nan = Version(1);
  nan.parameters[0] = std::nanf("");
  ASSERT_EQ(weights_->Write(nan, milliseconds(1000)), transport::WriteResult::kOk);
  // The weights topic is keep-last 1: the next bad sample only once this one
  // has been taken.
  WaitForStatus([](const Status& s) {
    return s.rejected_samples[static_cast<int>(RejectReason::kNonFinite)] == 1;
  });
  const uint8_t garbage[] = {1, 2, 3};
  ASSERT_EQ(weights_->bytes().Write(garbage, transport::After(milliseconds(1000))),
            transport::WriteResult::kOk);
  const Status s = WaitForStatus([](const Status& s) {
    return s.rejected_samples[static_cast<int>(RejectReason::kNonFinite)] == 1 &&
           s.rejected_samples[static_cast<int>(RejectReason::kTruncated)] == 1;
  });
  uint64_t total = 0;
  for (uint64_t n : s.rejected_samples) total += n;
  EXPECT_EQ(total, 2u) << "each bad sample is counted once, under its own reason";
  EXPECT_EQ(s.weights_version, 0u) << "the bad weights must not be installed";
}

TEST_F(ActorLoopTest, HeartbeatsCountWeightVersionsNeverRun) {
  ASSERT_TRUE(weights_->WaitForReaders(1, transport::After(std::chrono::seconds(10))));
  ASSERT_EQ(weights_->Write(Version(1), milliseconds(1000)), transport::WriteResult::kOk);
  EXPECT_EQ(WaitForStatus([](const Status& s) { return s.weights_version == 1; }).weights_skipped,
            0u);
  // Versions 2 and 3 never reach this actor.
  ASSERT_EQ(weights_->Write(Version(4), milliseconds(1000)), transport::WriteResult::kOk);
  const Status s = WaitForStatus([](const Status& s) { return s.weights_version == 4; });
  EXPECT_EQ(s.weights_skipped, 2u);
}

// Another run on the same domain publishes weights, a task for any actor and
// a stop: the actor hears none of it (the partitions), and a sample stamped
// with the other run that is written into this run's partition anyway is
// counted as foreign and dropped. Then its own run's weights arrive and are
// installed, so the actor was listening all along, and it is still serving.
TEST_F(ActorLoopTest, AnotherRunsTasksWeightsAndStopNeverReachIt) {
  ASSERT_TRUE(weights_->WaitForReaders(1, transport::After(std::chrono::seconds(10))));
  auto other_weights = transport_->MakeWriter<Weights>(kOtherRun);
  auto other_tasks = transport_->MakeWriter<Task>(kOtherRun);
  auto other_control = transport_->MakeWriter<Control>(kOtherRun);
  auto other_status = transport_->MakeReader<Status>(kOtherRun);
  EXPECT_EQ(other_weights->MatchedReaders(), 0) << "another run's writer met this run's actor";
  Weights theirs = Version(7);
  ASSERT_EQ(other_weights->Write(theirs, milliseconds(1000)), transport::WriteResult::kOk);
  Task task;
  task.split = "train";
  task.protocol = Protocol::kEval;
  ASSERT_EQ(other_tasks->Write(task, milliseconds(1000)), transport::WriteResult::kOk);
  Control stop;
  stop.sequence = 1;
  stop.command = ControlCommand::kStop;
  ASSERT_EQ(other_control->Write(stop, milliseconds(1000)), transport::WriteResult::kOk);
  // A foreign run id inside this run's partition.
  transport::Writer<Weights> intruder(
      transport_->link().OpenWriter(transport::Topic::kWeights, transport::RunPartition(kRun)),
      kOtherRun);
  ASSERT_EQ(intruder.Write(Version(8), milliseconds(1000)), transport::WriteResult::kOk);
  WaitForStatus([](const Status& s) {
    return s.rejected_samples[static_cast<int>(RejectReason::kForeignRun)] == 1;
  });
  ASSERT_EQ(weights_->Write(Version(2), milliseconds(1000)), transport::WriteResult::kOk);
  const Status s = WaitForStatus([](const Status& s) { return s.weights_version == 2; });
  EXPECT_GT(s.slots, 0) << "another run's stop drained this actor";
  EXPECT_EQ(s.rollouts, 0u) << "the actor took another run's task";
  EXPECT_EQ(s.episodes, 0u) << "the actor ran another run's task";
  Status heard;
  EXPECT_EQ(other_status->Take(&heard, milliseconds(300)), transport::ReadResult::kTimeout)
      << "another run heard this actor's heartbeat";
}

// `budvln actor` chooses its run by hearing the learner on a reader of every
// run and hands that reader to the loop (ActorLoop::Joined), so a stop the
// learner writes at once is heard even if the learner then exits before any
// new reader could have met it. On that shared reader another run's stop is
// skipped, and its own run's stop ends the loop.
class JoinedActorLoopTest : public ActorCoreTest {};

TEST_F(JoinedActorLoopTest, AnActorJoinedThroughEveryRunsReaderHearsOnlyItsRunsStop) {
  transport::TransportConfig tc;
  tc.backend = "memory";
  tc.domain_id = 8;
  auto transport = transport::Transport::Create(tc, "test");
  auto every = transport->MakeReader<Control>(RunId{});
  auto control = transport->MakeWriter<Control>(kRun);
  auto other_control = transport->MakeWriter<Control>(kOtherRun);
  auto weights = transport->MakeWriter<Weights>(kRun);
  auto status = transport->MakeReader<Status>(kRun);
  Control run;
  run.sequence = 1;
  run.learner = "learner pid 1";
  run.run_name = "joined";
  ASSERT_EQ(control->Write(run, milliseconds(1000)), transport::WriteResult::kOk);
  ActorLoop::Joined joined;
  ASSERT_EQ(every->Take(&joined.heard, milliseconds(1000)), transport::ReadResult::kOk);
  ASSERT_EQ(every->last_run(), kRun);
  joined.control = std::move(every);

  ActorConfig config;
  config.heartbeat_seconds = 0.01;
  config.task_wait_seconds = 0.01;
  auto core = Make(2, &one_);
  ActorLoop loop(config, core.get(), transport.get(), 42, kRun, std::move(joined));
  std::atomic<bool> returned{false};
  std::thread thread([&] {
    loop.Run();
    returned.store(true);
  });
  Control stop;
  stop.sequence = 9;
  stop.command = ControlCommand::kStop;
  ASSERT_EQ(other_control->Write(stop, milliseconds(1000)), transport::WriteResult::kOk);
  // Weights of its own run, written after the other run's stop: once they
  // are installed that stop has been read, and the actor still has slots.
  ASSERT_TRUE(weights->WaitForReaders(1, transport::After(std::chrono::seconds(10))));
  Weights w;
  w.version = 1;
  w.architecture_hash = core->policy().params().ArchHash();
  model::PackCanonical(core->policy().params(), &w.parameters);
  ASSERT_EQ(weights->Write(w, milliseconds(1000)), transport::WriteResult::kOk);
  Status s;
  bool installed = false;
  for (auto deadline = transport::After(std::chrono::seconds(20));
       !installed && transport::Clock::now() < deadline;) {
    installed =
        status->Take(&s, milliseconds(100)) == transport::ReadResult::kOk && s.weights_version == 1;
  }
  ASSERT_TRUE(installed) << "the actor never installed its run's weights";
  EXPECT_GT(s.slots, 0) << "another run's stop drained this actor";
  EXPECT_FALSE(returned.load()) << "another run's stop ended this actor";
  stop.sequence = 2;
  ASSERT_EQ(control->Write(stop, milliseconds(1000)), transport::WriteResult::kOk);
  for (auto deadline = transport::After(std::chrono::seconds(20));
       !returned.load() && transport::Clock::now() < deadline;) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_TRUE(returned.load()) << "its run's stop did not end the actor";
  loop.Stop();
  thread.join();
}

}  // namespace
}  // namespace budvln::actors
