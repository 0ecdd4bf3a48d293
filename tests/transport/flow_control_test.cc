// The credit gate of keep-all topics (transport/internal/flow_control.h)
// driven directly over Fast DDS, for the orderings the whole-link tests
// cannot force.
#include "transport/internal/flow_control.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "sample_records.h"
#include "shm_guard.h"
#include "transport/internal/dds_adapter.h"
#include "transport/topics.h"

namespace budvln::transport::internal {
namespace {

using std::chrono::milliseconds;

bool WaitMatched(const DdsChunkWriter& w, int n) {
  const auto deadline = After(milliseconds(5000));
  while (w.Matched() < n) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

// Delivery is asynchronous: waits for the next chunk.
bool TakeWithin(DdsChunkReader* r, ChunkHeader* header, std::vector<uint8_t>* payload) {
  const auto deadline = After(milliseconds(5000));
  while (!r->TakeNext(header, payload)) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(milliseconds(1));
  }
  return true;
}

// A reader's credit can be heard before its data reader is matched: the
// messages sent in between never reach it. The gate must not hold their ids
// against it once it matches (this ordering hung training runs: the learner
// waited forever on the tasks topic with every actor idle).
TEST(FlowGate, CreditHeardBeforeTheDataReaderMatchesDoesNotShutTheGate) {
  testing::ShmGuard shm;
  ParticipantOptions options;
  options.domain_id = testing::FreshDomainId();
  options.profile = "budvln_participant_loopback";
  auto p = CreateParticipant(options);
  const TopicSpec& spec = Spec(Topic::kTasks);
  ASSERT_TRUE(spec.keep_all);

  const uint64_t stream = 7;
  auto data = CreateChunkWriter(p, DataTopic(spec));
  FlowGate gate(p, spec, stream);
  std::atomic<bool> closed{false};

  // Reader A is complete and keeps up; reader B so far is only its credits.
  auto a_data = CreateChunkReader(p, DataTopic(spec), [] {});
  CreditSender a_credits(p, spec);
  CreditSender b_credits(p, spec);
  ASSERT_TRUE(WaitMatched(*data, 1));

  ChunkHeader h;
  h.stream_id = stream;
  h.count = 1;
  const std::vector<uint8_t> payload(8, 1);
  h.message_size = payload.size();
  ChunkHeader got;
  std::vector<uint8_t> got_payload;
  uint64_t id = 0;
  auto send = [&](milliseconds timeout) {
    h.message_id = id + 1;
    if (gate.WaitOpen(h.message_id, *data, After(timeout), closed) != FlowGate::Wait::kOpen) {
      return false;
    }
    if (data->Write(h, payload) != DdsChunkWriter::Result::kOk) return false;
    ++id;
    if (!TakeWithin(a_data.get(), &got, &got_payload)) return false;  // A takes everything
    a_credits.Consumed(got.stream_id, got.message_id);
    return true;
  };

  // Messages go out while B's data reader does not exist, until B (has taken
  // nothing: counted from when it was first heard) holds the gate shut,
  // `depth` messages after that.
  int sent = 0;
  while (send(milliseconds(300))) ASSERT_LT(++sent, 4 * spec.depth) << "B never shut the gate";
  EXPECT_GE(sent, spec.depth);

  // B's data reader matches: from now on B receives; the gate opens.
  auto b_data = CreateChunkReader(p, DataTopic(spec), [] {});
  std::thread matcher([&] { ASSERT_TRUE(WaitMatched(*data, 2)); });
  EXPECT_TRUE(send(milliseconds(10000)));
  matcher.join();
  ASSERT_TRUE(TakeWithin(b_data.get(), &got, &got_payload));
  EXPECT_EQ(got.message_id, id);  // the first message B could get

  // And B still back-pressures: `depth` more past what it took, then shut.
  b_credits.Consumed(stream, got.message_id);
  for (int i = 0; i < spec.depth; ++i) ASSERT_TRUE(send(milliseconds(10000))) << "message " << i;
  EXPECT_FALSE(send(milliseconds(200)));
}

// A reader that takes nothing for longer than kCreditStale stays counted:
// its credit thread sends keep-alives although no credit changes, so the
// gate still shuts `depth` messages past what it took (a reader the gate
// forgot would be flooded).
TEST(FlowGate, AnIdleReaderStaysLiveThroughItsKeepAlives) {
  testing::ShmGuard shm;
  ParticipantOptions options;
  options.domain_id = testing::FreshDomainId();
  options.profile = "budvln_participant_loopback";
  auto p = CreateParticipant(options);
  const TopicSpec& spec = Spec(Topic::kRollouts);
  ASSERT_TRUE(spec.keep_all);

  const uint64_t stream = 9;
  auto data = CreateChunkWriter(p, DataTopic(spec));
  FlowGate gate(p, spec, stream);
  std::atomic<bool> closed{false};
  auto reader = CreateChunkReader(p, DataTopic(spec), [] {});
  CreditSender credits(p, spec);
  ASSERT_TRUE(WaitMatched(*data, 1));

  ChunkHeader h;
  h.stream_id = stream;
  h.count = 1;
  const std::vector<uint8_t> payload(8, 2);
  h.message_size = payload.size();
  uint64_t id = 0;
  auto send = [&](milliseconds timeout) {
    h.message_id = id + 1;
    if (gate.WaitOpen(h.message_id, *data, After(timeout), closed) != FlowGate::Wait::kOpen) {
      return false;
    }
    if (data->Write(h, payload) != DdsChunkWriter::Result::kOk) return false;
    ++id;
    return true;
  };
  ASSERT_TRUE(send(milliseconds(10000)));  // the gate has heard the reader

  std::this_thread::sleep_for(kCreditStale + std::chrono::seconds(1));
  for (int i = 1; i < spec.depth; ++i) ASSERT_TRUE(send(milliseconds(10000))) << "message " << i;
  EXPECT_FALSE(send(milliseconds(300))) << "the idle reader was forgotten";
}

}  // namespace
}  // namespace budvln::transport::internal
