// One conformance suite, run against both implementations of the seam: the
// in-memory twin and Fast DDS (loopback profile, a fresh domain id per test).
// What passes here for "memory" is what actor and learner tests rely on; what
// passes for "dds" is what a cluster gets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

#include "sample_records.h"
#include "shm_guard.h"
#include "transport/codec.h"
#include "transport/transport.h"

namespace budvln::transport {
namespace {

using std::chrono::milliseconds;
using testing::Same;

constexpr milliseconds kMatch(5000);   // discovery on loopback takes ~10-100 ms
constexpr milliseconds kArrive(5000);  // generous: sanitizer builds are slow
constexpr milliseconds kSilence(300);  // how long "nothing arrives" is watched

class Conformance : public ::testing::TestWithParam<std::string> {
 protected:
  TransportConfig Config(int domain) const {
    TransportConfig c;
    c.backend = GetParam();
    c.domain_id = domain;
    c.profile = "loopback";
    return c;
  }
  std::unique_ptr<Transport> Make(int domain, const char* name) {
    return Transport::Create(Config(domain), name);
  }
  testing::ShmGuard shm_;
  const int domain_ = testing::FreshDomainId();
};

template <typename R>
void ExpectRoundTrip(Transport* a, Transport* b, const R& record) {
  auto w = a->MakeWriter<R>(testing::kTestRun);
  auto r = b->MakeReader<R>(testing::kTestRun);
  ASSERT_TRUE(w->WaitForReaders(1, After(kMatch)));
  ASSERT_TRUE(r->WaitForWriters(1, After(kMatch)));
  ASSERT_EQ(w->Write(record, kArrive), WriteResult::kOk);
  R got;
  ASSERT_EQ(r->Take(&got, kArrive), ReadResult::kOk);
  EXPECT_TRUE(Same(record, got));
  std::vector<uint8_t> sent, received;
  Encode(record, testing::kTestRun, &sent);
  Encode(got, testing::kTestRun, &received);
  EXPECT_EQ(sent, received);
  EXPECT_EQ(r->stats().delivered, 1u);
  EXPECT_EQ(r->stats().total_rejected(), 0u);
}

TEST_P(Conformance, EveryRecordKindRoundTrips) {
  auto a = Make(domain_, "a"), b = Make(domain_, "b");
  Rng rng(11);
  ExpectRoundTrip(a.get(), b.get(), testing::MakeTask(&rng));
  ExpectRoundTrip(a.get(), b.get(), testing::MakeStatus(&rng));
  ExpectRoundTrip(a.get(), b.get(), testing::MakeControl(&rng));
  // 4 x 60 steps of 64x64 RGB: ~2.9 MB, three 1 MiB chunks over DDS.
  ExpectRoundTrip(a.get(), b.get(), testing::MakeRollout(&rng, ObsKind::kPixels, 4, 60));
  ExpectRoundTrip(a.get(), b.get(), testing::MakeRollout(&rng, ObsKind::kFeatures, 1, 50));
  ExpectRoundTrip(a.get(), b.get(), testing::MakeWeights(&rng, 2'500'000, 3));  // 10 MB
}

TEST_P(Conformance, KeepAllBlocksWhenTheReaderIsFullAndLosesNothing) {
  auto a = Make(domain_, "a"), b = Make(domain_, "b");
  auto w = a->MakeWriter<Task>(testing::kTestRun);
  auto r = b->MakeReader<Task>(testing::kTestRun);
  ASSERT_TRUE(w->WaitForReaders(1, After(kMatch)));
  Rng rng(12);
  // The reader takes nothing: the writer may be `depth` messages ahead of it,
  // then Write blocks until its deadline. Both implementations agree exactly.
  // The first `depth` may wait for the reader's first credit (DDS: its flow
  // topic is discovered on its own schedule), so they get kArrive.
  const int bound = Spec(Topic::kTasks).depth;
  int written = 0;
  for (; written < bound; ++written) {
    Task t = testing::MakeTask(&rng);
    t.task_id = static_cast<uint64_t>(written);
    ASSERT_EQ(w->Write(t, kArrive), WriteResult::kOk) << written;
  }
  Task extra = testing::MakeTask(&rng);
  extra.task_id = static_cast<uint64_t>(bound);
  EXPECT_EQ(w->Write(extra, milliseconds(300)), WriteResult::kTimeout);
  // Drain: every message arrives once, in order; then writing works again.
  for (int i = 0; i < written; ++i) {
    Task t;
    ASSERT_EQ(r->Take(&t, kArrive), ReadResult::kOk) << i;
    EXPECT_EQ(t.task_id, static_cast<uint64_t>(i));
  }
  Task t;
  EXPECT_EQ(r->Take(&t, milliseconds(100)), ReadResult::kTimeout);
  t.task_id = 99999;
  EXPECT_EQ(w->Write(t, kArrive), WriteResult::kOk);
  ASSERT_EQ(r->Take(&t, kArrive), ReadResult::kOk);
  EXPECT_EQ(t.task_id, 99999u);
}

TEST_P(Conformance, LateJoiningReaderGetsTheLatestWeights) {
  auto learner = Make(domain_, "learner");
  auto w = learner->MakeWriter<Weights>(testing::kTestRun);
  Rng rng(13);
  for (uint64_t v = 1; v <= 3; ++v) {
    ASSERT_EQ(w->Write(testing::MakeWeights(&rng, 300'000, v), kArrive), WriteResult::kOk);
  }
  auto actor = Make(domain_, "actor");
  auto r = actor->MakeReader<Weights>(testing::kTestRun);
  Weights got;
  uint64_t last = 0;
  int delivered = 0;
  // Keep-last 1: the reader sees version 3, possibly after older versions
  // that were in flight, never a version going backwards.
  while (last < 3 && r->Take(&got, kArrive) == ReadResult::kOk) {
    EXPECT_GT(got.version, last);
    last = got.version;
    ++delivered;
  }
  EXPECT_EQ(last, 3u);
  EXPECT_EQ(got.parameters.size(), 300'000u);
  if (GetParam() == "memory") {
    EXPECT_EQ(delivered, 1);
  }
  // A re-sent old version is dropped as a policy-version error.
  // (Until it is counted: were version 4 written before it arrived, keep-last
  // could replace it unseen.)
  ASSERT_EQ(w->Write(testing::MakeWeights(&rng, 10, 2), kArrive), WriteResult::kOk);
  const auto counted_by = After(kArrive);
  const auto stale = [&] {
    return r->stats().rejected[static_cast<int>(RejectReason::kBadPolicyVersion)];
  };
  while (stale() == 0 && Clock::now() < counted_by) {
    ASSERT_EQ(r->Take(&got, milliseconds(50)), ReadResult::kTimeout);
  }
  ASSERT_EQ(stale(), 1u);
  ASSERT_EQ(w->Write(testing::MakeWeights(&rng, 10, 4), kArrive), WriteResult::kOk);
  ASSERT_EQ(r->Take(&got, kArrive), ReadResult::kOk);
  EXPECT_EQ(got.version, 4u);
  // The same version again (the learner re-sends its weights while a round
  // stalls) is a duplicate: not delivered, not counted as a bad sample.
  ASSERT_EQ(w->Write(testing::MakeWeights(&rng, 10, 4), kArrive), WriteResult::kOk);
  EXPECT_EQ(r->Take(&got, kSilence), ReadResult::kTimeout);
  EXPECT_EQ(r->stats().rejected[static_cast<int>(RejectReason::kBadPolicyVersion)], 1u);
  EXPECT_EQ(r->stats().total_rejected(), 1u);
}

TEST_P(Conformance, MalformedSamplesAreCountedWhileGoodOnesFlow) {
  auto a = Make(domain_, "actor"), b = Make(domain_, "learner");
  auto w = a->MakeWriter<Rollout>(testing::kTestRun);
  auto r = b->MakeReader<Rollout>(testing::kTestRun);
  r->set_max_policy_version(100);
  ASSERT_TRUE(w->WaitForReaders(1, After(kMatch)));
  // The learner takes as the samples come (more than a window of them).
  std::vector<uint64_t> received;
  std::thread learner([&] {
    Rollout got;
    while (received.size() < 4 && r->Take(&got, kArrive) == ReadResult::kOk) {
      received.push_back(got.task_id);
    }
  });
  Rng rng(14);
  std::vector<uint8_t> good;
  int sent_good = 0;
  const auto send_good = [&] {
    Rollout ro = testing::MakeRollout(&rng, ObsKind::kFeatures, 1, 10, 0, 16);
    ro.task_id = static_cast<uint64_t>(sent_good++);
    ro.policy_version = 5;
    ro.trajectories[0].steps[0].logprobs[0] = -1.2345f;
    ASSERT_EQ(w->Write(ro, kArrive), WriteResult::kOk);
    Encode(ro, testing::kTestRun, &good);
  };
  const auto send_raw = [&](const std::vector<uint8_t>& bytes) {
    ASSERT_EQ(w->bytes().Write(bytes, After(kArrive)), WriteResult::kOk);
  };
  send_good();
  auto bad = good;
  bad.resize(bad.size() / 2);  // truncated
  send_raw(bad);
  send_good();
  bad = good;
  bad[4] = static_cast<uint8_t>(transport::kWireVersion + 1);  // wrong schema version
  send_raw(bad);
  // NaN in a log-probability: find the sentinel value the good rollouts carry.
  const float sentinel = -1.2345f, nan = std::nanf("");
  const auto find = [&](const void* pattern, size_t n) {
    const auto* p = static_cast<const uint8_t*>(pattern);
    const auto it = std::search(good.begin(), good.end(), p, p + n);
    EXPECT_NE(it, good.end());
    return static_cast<size_t>(it - good.begin());
  };
  bad = good;
  std::memcpy(bad.data() + find(&sentinel, 4), &nan, 4);
  send_raw(bad);
  send_good();
  bad = good;  // a string length beyond the limit
  const uint32_t len = 5, too_long = 5000;
  const std::string split = "train";
  const size_t split_at = find(split.data(), split.size());
  ASSERT_EQ(std::memcmp(bad.data() + split_at - 4, &len, 4), 0);
  std::memcpy(bad.data() + split_at - 4, &too_long, 4);
  send_raw(bad);
  Rollout future = testing::MakeRollout(&rng, ObsKind::kNone, 1, 3);
  future.policy_version = 101;
  ASSERT_EQ(w->Write(future, kArrive), WriteResult::kOk);
  send_good();
  EXPECT_EQ(w->bytes().Write(std::vector<uint8_t>(Spec(Topic::kRollouts).max_message_bytes + 1),
                             After(kArrive)),
            WriteResult::kTooLarge);

  learner.join();
  EXPECT_EQ(received, (std::vector<uint64_t>{0, 1, 2, 3}));
  const ReaderStats s = r->stats();
  EXPECT_EQ(s.delivered, 4u);
  EXPECT_EQ(s.rejected[static_cast<int>(RejectReason::kTruncated)], 1u);
  EXPECT_EQ(s.rejected[static_cast<int>(RejectReason::kWrongVersion)], 1u);
  EXPECT_EQ(s.rejected[static_cast<int>(RejectReason::kNonFinite)], 1u);
  EXPECT_EQ(s.rejected[static_cast<int>(RejectReason::kOversized)], 1u);
  EXPECT_EQ(s.rejected[static_cast<int>(RejectReason::kBadPolicyVersion)], 1u);
  EXPECT_EQ(s.total_rejected(), 5u);
}

TEST_P(Conformance, TwoDomainsDoNotSeeEachOther) {
  const int other = testing::FreshDomainId();  // reserved: no concurrent test uses it
  auto a = Make(domain_, "a"), b = Make(other, "b"), c = Make(domain_, "c");
  auto w = a->MakeWriter<Control>(testing::kTestRun);
  auto wrong = b->MakeReader<Control>(testing::kTestRun);
  auto right = c->MakeReader<Control>(testing::kTestRun);
  ASSERT_TRUE(w->WaitForReaders(1, After(kMatch)));
  Control ctl;
  ctl.command = ControlCommand::kStop;
  ASSERT_EQ(w->Write(ctl, kArrive), WriteResult::kOk);
  ASSERT_EQ(right->Take(&ctl, kArrive), ReadResult::kOk);
  EXPECT_EQ(ctl.command, ControlCommand::kStop);
  EXPECT_EQ(wrong->Take(&ctl, kSilence), ReadResult::kTimeout);
  EXPECT_EQ(wrong->MatchedWriters(), 0);
  EXPECT_EQ(w->MatchedReaders(), 1);
}

// Two runs on one domain, in one process each side: every endpoint of a run
// matches only the other side's endpoint of the same run (the partitions),
// for a keep-all topic with its credit topic (tasks) and a transient-local
// one (weights), so nothing of run B ever reaches a reader of run A.
TEST_P(Conformance, TwoRunsOnOneDomainDoNotSeeEachOther) {
  const RunId run_a = testing::kTestRun, run_b = testing::kOtherRun;
  auto learners = Make(domain_, "learners"), actors = Make(domain_, "actors");
  auto tasks_a = learners->MakeWriter<Task>(run_a), tasks_b = learners->MakeWriter<Task>(run_b);
  auto weights_a = learners->MakeWriter<Weights>(run_a);
  auto weights_b = learners->MakeWriter<Weights>(run_b);
  Rng rng(21);
  // Written before the readers exist: transient-local hands each its own run's.
  ASSERT_EQ(weights_a->Write(testing::MakeWeights(&rng, 8, 1), kArrive), WriteResult::kOk);
  ASSERT_EQ(weights_b->Write(testing::MakeWeights(&rng, 8, 2), kArrive), WriteResult::kOk);
  auto in_a = actors->MakeReader<Task>(run_a), in_b = actors->MakeReader<Task>(run_b);
  auto w_in_a = actors->MakeReader<Weights>(run_a), w_in_b = actors->MakeReader<Weights>(run_b);
  ASSERT_TRUE(tasks_a->WaitForReaders(1, After(kMatch)));
  ASSERT_TRUE(tasks_b->WaitForReaders(1, After(kMatch)));
  for (int i = 0; i < 3; ++i) {
    Task t = testing::MakeTask(&rng);
    t.task_id = 100 + i;
    ASSERT_EQ(tasks_a->Write(t, kArrive), WriteResult::kOk);
    t.task_id = 200 + i;
    ASSERT_EQ(tasks_b->Write(t, kArrive), WriteResult::kOk);
  }
  Task t;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(in_a->Take(&t, kArrive), ReadResult::kOk);
    EXPECT_EQ(t.task_id, 100u + i);
    EXPECT_EQ(in_a->last_run(), run_a);
    ASSERT_EQ(in_b->Take(&t, kArrive), ReadResult::kOk);
    EXPECT_EQ(t.task_id, 200u + i);
  }
  EXPECT_EQ(in_a->Take(&t, kSilence), ReadResult::kTimeout);
  EXPECT_EQ(in_b->Take(&t, kSilence), ReadResult::kTimeout);
  Weights w;
  ASSERT_EQ(w_in_a->Take(&w, kArrive), ReadResult::kOk);
  EXPECT_EQ(w.version, 1u);
  ASSERT_EQ(w_in_b->Take(&w, kArrive), ReadResult::kOk);
  EXPECT_EQ(w.version, 2u);
  EXPECT_EQ(w_in_a->Take(&w, kSilence), ReadResult::kTimeout);
  // Matched counts see one run only; nothing was counted as foreign.
  EXPECT_EQ(tasks_a->MatchedReaders(), 1);
  EXPECT_EQ(in_b->MatchedWriters(), 1);
  EXPECT_EQ(in_a->stats().total_rejected() + w_in_a->stats().total_rejected(), 0u);
}

// A reader of no run (how `budvln actor` finds a learner) hears every run
// and says whose each message was.
TEST_P(Conformance, AReaderOfEveryRunHearsEachAndNamesIt) {
  auto learners = Make(domain_, "learners"), actor = Make(domain_, "actor");
  auto any = actor->MakeReader<Control>(RunId{});
  auto a = learners->MakeWriter<Control>(testing::kTestRun);
  auto b = learners->MakeWriter<Control>(testing::kOtherRun);
  ASSERT_TRUE(a->WaitForReaders(1, After(kMatch)));
  ASSERT_TRUE(b->WaitForReaders(1, After(kMatch)));
  Control c;
  c.run_name = "a";
  ASSERT_EQ(a->Write(c, kArrive), WriteResult::kOk);
  ASSERT_EQ(any->Take(&c, kArrive), ReadResult::kOk);
  EXPECT_EQ(c.run_name, "a");
  EXPECT_EQ(any->last_run(), testing::kTestRun);
  c.run_name = "b";
  ASSERT_EQ(b->Write(c, kArrive), WriteResult::kOk);
  ASSERT_EQ(any->Take(&c, kArrive), ReadResult::kOk);
  EXPECT_EQ(c.run_name, "b");
  EXPECT_EQ(any->last_run(), testing::kOtherRun);
}

// A message stamped with another run but written into this run's partition
// (a peer that bypasses the typed endpoints) is counted and dropped; one
// with a zero run id is malformed.
TEST_P(Conformance, AForeignOrZeroRunIdInTheRunsPartitionIsCountedAndDropped) {
  auto a = Make(domain_, "peer"), b = Make(domain_, "learner");
  auto mine = b->MakeReader<Status>(testing::kTestRun);
  auto bytes = a->link().OpenWriter(Topic::kStatus, RunPartition(testing::kTestRun));
  Writer<Status> foreign(a->link().OpenWriter(Topic::kStatus, RunPartition(testing::kTestRun)),
                         testing::kOtherRun);
  auto ours = a->MakeWriter<Status>(testing::kTestRun);
  ASSERT_TRUE(ours->WaitForReaders(1, After(kMatch)));
  ASSERT_TRUE(foreign.WaitForReaders(1, After(kMatch)));
  ASSERT_TRUE(bytes->WaitForReaders(1, After(kMatch)));
  Rng rng(5);
  std::vector<uint8_t> zero_run;
  Encode(testing::MakeStatus(&rng), testing::kTestRun, &zero_run);
  std::fill(zero_run.begin() + 8, zero_run.begin() + 24, uint8_t{0});
  Status s = testing::MakeStatus(&rng);
  // Status is best-effort: repeat until each kind has been seen once.
  ReaderStats st;
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(foreign.Write(s, milliseconds(0)), WriteResult::kOk);
    ASSERT_EQ(bytes->Write(zero_run, After(milliseconds(0))), WriteResult::kOk);
    std::this_thread::sleep_for(milliseconds(20));
    Status got;
    EXPECT_EQ(mine->Take(&got, milliseconds(0)), ReadResult::kTimeout);
    st = mine->stats();
    if (st.rejected[static_cast<int>(RejectReason::kForeignRun)] > 0 &&
        st.rejected[static_cast<int>(RejectReason::kBadHeader)] > 0) {
      break;
    }
  }
  EXPECT_GT(st.rejected[static_cast<int>(RejectReason::kForeignRun)], 0u);
  EXPECT_GT(st.rejected[static_cast<int>(RejectReason::kBadHeader)], 0u);
  EXPECT_EQ(st.delivered, 0u);
  bool arrived = false;
  for (int k = 0; k < 100 && !arrived; ++k) {
    ASSERT_EQ(ours->Write(s, milliseconds(0)), WriteResult::kOk);
    arrived = mine->Take(&s, milliseconds(50)) == ReadResult::kOk;
  }
  EXPECT_TRUE(arrived) << "the run's own heartbeat did not get through";
}

TEST_P(Conformance, CloseUnblocksTakeAndWrite) {
  auto a = Make(domain_, "a"), b = Make(domain_, "b");
  auto r = b->MakeReader<Status>(testing::kTestRun);
  auto tasks_w = a->MakeWriter<Task>(testing::kTestRun);
  auto tasks_r = b->MakeReader<Task>(testing::kTestRun);
  ASSERT_TRUE(tasks_w->WaitForReaders(1, After(kMatch)));
  std::thread closer([&] {
    std::this_thread::sleep_for(milliseconds(100));
    r->Close();
    tasks_w->Close();
  });
  const auto t0 = Clock::now();
  Status s;
  EXPECT_EQ(r->Take(&s, milliseconds(20000)), ReadResult::kClosed);
  // Fill the tasks queue until Write blocks; Close ends it with kClosed.
  WriteResult res = WriteResult::kOk;
  for (int i = 0; i < 10000 && res == WriteResult::kOk; ++i) {
    res = tasks_w->Write(Task{}, milliseconds(20000));
  }
  closer.join();
  EXPECT_EQ(res, WriteResult::kClosed);
  EXPECT_LT(Clock::now() - t0, milliseconds(5000));
}

TEST_P(Conformance, StatusIsKeepLastAndNeverBlocks) {
  auto a = Make(domain_, "actor"), b = Make(domain_, "learner");
  auto w = a->MakeWriter<Status>(testing::kTestRun);
  auto r = b->MakeReader<Status>(testing::kTestRun);
  ASSERT_TRUE(w->WaitForReaders(1, After(kMatch)));
  ASSERT_TRUE(r->WaitForWriters(1, After(kMatch)));
  Rng rng(15);
  const int n = 4 * Spec(Topic::kStatus).depth;
  for (int i = 0; i < n; ++i) {  // nobody takes: a keep-last writer never blocks
    Status s = testing::MakeStatus(&rng);
    s.episodes = static_cast<uint64_t>(i);
    ASSERT_EQ(w->Write(s, milliseconds(0)), WriteResult::kOk);
  }
  std::this_thread::sleep_for(kSilence);
  Status s;
  uint64_t last = 0;
  int got = 0;
  while (r->Take(&s, milliseconds(50)) == ReadResult::kOk) {
    EXPECT_TRUE(got == 0 || s.episodes > last);
    last = s.episodes;
    ++got;
  }
  EXPECT_GE(got, 1) << "nothing arrived: the keep-last check below would be vacuous";
  EXPECT_LE(got, Spec(Topic::kStatus).depth);  // the reader kept the newest only
  // Best-effort: a heartbeat repeated gets through.
  bool arrived = false;
  for (int k = 0; k < 100 && !arrived; ++k) {
    s.episodes = static_cast<uint64_t>(n) + static_cast<uint64_t>(k);
    ASSERT_EQ(w->Write(s, milliseconds(0)), WriteResult::kOk);
    arrived = r->Take(&s, milliseconds(50)) == ReadResult::kOk;
  }
  EXPECT_TRUE(arrived);
}

INSTANTIATE_TEST_SUITE_P(Backends, Conformance, ::testing::Values("memory", "dds"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace budvln::transport
