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
// Every endpoint of these tests is in one partition (link.h).
const std::string kPartition = "budvln-test";

bool WaitMatched(const DdsChunkWriter& w, int n) {
  const auto deadline = After(milliseconds(5000));
  while (w.Matched() < n) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

// Credits arrive on their own topic, discovered apart from the data topic:
// waits until the gate has heard `n` readers (a reader first heard later
// counts from the gate's position then).
bool WaitHeard(FlowGate* gate, int n) {
  const auto deadline = After(milliseconds(5000));
  while (gate->ReadersHeard() < n) {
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

// One writer of a keep-all topic on a loopback participant of its own:
// its data writer and its gate. Offer() sends message `id + 1` (8 bytes) if
// the gate opens within `timeout`. Readers and credit senders of a test are
// made on `p` after it, so they are gone before it.
struct GatedWriter {
  GatedWriter(Topic topic, uint64_t stream_id)
      : spec(Spec(topic)),
        p(CreateParticipant(LoopbackOptions())),
        data(CreateChunkWriter(p, DataTopic(spec, kPartition))),
        gate(p, spec, stream_id, kPartition) {
    h.stream_id = stream_id;
    h.count = 1;
    h.message_size = payload.size();
  }
  static ParticipantOptions LoopbackOptions() {
    ParticipantOptions options;
    options.domain_id = testing::FreshDomainId();
    options.profile = "budvln_participant_loopback";
    return options;
  }
  bool Offer(milliseconds timeout) {
    h.message_id = id + 1;
    if (gate.WaitOpen(h.message_id, *data, After(timeout), closed) != FlowGate::Wait::kOpen) {
      return false;
    }
    if (data->Write(h, payload) != DdsChunkWriter::Result::kOk) return false;
    ++id;
    return true;
  }

  testing::ShmGuard shm;  // first: checks for leftovers after the rest is gone
  const TopicSpec& spec;
  std::shared_ptr<DdsParticipant> p;
  std::unique_ptr<DdsChunkWriter> data;
  FlowGate gate;
  std::atomic<bool> closed{false};
  ChunkHeader h;
  const std::vector<uint8_t> payload = std::vector<uint8_t>(8, 1);
  uint64_t id = 0;  // the last message sent
};

// A reader's credit can be heard before its data reader is matched: the
// messages sent in between never reach it. The gate must not hold their ids
// against it once it matches (this ordering hung training runs: the learner
// waited forever on the tasks topic with every actor idle).
TEST(FlowGate, CreditHeardBeforeTheDataReaderMatchesDoesNotShutTheGate) {
  GatedWriter w(Topic::kTasks, 7);
  const TopicSpec& spec = w.spec;
  ASSERT_TRUE(spec.keep_all);

  // Reader A is complete and keeps up; reader B so far is only its credits.
  auto a_data = CreateChunkReader(w.p, DataTopic(spec, kPartition), [] {});
  CreditSender a_credits(w.p, spec, kPartition);
  CreditSender b_credits(w.p, spec, kPartition);
  ASSERT_TRUE(WaitMatched(*w.data, 1));
  // Both credit topics are discovered on their own schedule: until the gate
  // has heard B, nothing holds it shut (CI once sent 4 * depth messages
  // before B's first credit arrived).
  ASSERT_TRUE(WaitHeard(&w.gate, 2));

  ChunkHeader got;
  std::vector<uint8_t> got_payload;
  auto send = [&](milliseconds timeout) {
    if (!w.Offer(timeout)) return false;
    if (!TakeWithin(a_data.get(), &got, &got_payload)) return false;  // A takes everything
    a_credits.Consumed(got.stream_id, got.message_id);
    return true;
  };

  // Messages go out while B's data reader does not exist, until B (has taken
  // nothing: counted from when it was first heard, before the first message)
  // holds the gate shut, `depth` messages after that. Each of those may take
  // as long as a loaded host needs; the one after them must not go out.
  for (int i = 0; i < spec.depth; ++i) {
    ASSERT_TRUE(send(milliseconds(10000))) << "the gate shut after " << i << " messages";
  }
  EXPECT_FALSE(send(milliseconds(300))) << "B did not shut the gate after depth messages";

  // B's data reader matches: from now on B receives; the gate opens.
  auto b_data = CreateChunkReader(w.p, DataTopic(spec, kPartition), [] {});
  std::thread matcher([&] { ASSERT_TRUE(WaitMatched(*w.data, 2)); });
  EXPECT_TRUE(send(milliseconds(10000)));
  matcher.join();
  ASSERT_TRUE(TakeWithin(b_data.get(), &got, &got_payload));
  EXPECT_EQ(got.message_id, w.id);  // the first message B could get

  // And B still back-pressures: `depth` more past what it took, then shut.
  b_credits.Consumed(w.h.stream_id, got.message_id);
  for (int i = 0; i < spec.depth; ++i) ASSERT_TRUE(send(milliseconds(10000))) << "message " << i;
  EXPECT_FALSE(send(milliseconds(200)));
}

// A reader that takes nothing for longer than kCreditStale stays counted:
// its credit thread sends keep-alives although no credit changes, so the
// gate still shuts `depth` messages past what it took (a reader the gate
// forgot would be flooded).
TEST(FlowGate, AnIdleReaderStaysLiveThroughItsKeepAlives) {
  GatedWriter w(Topic::kRollouts, 9);
  ASSERT_TRUE(w.spec.keep_all);
  auto reader = CreateChunkReader(w.p, DataTopic(w.spec, kPartition), [] {});
  CreditSender credits(w.p, w.spec, kPartition);
  ASSERT_TRUE(WaitMatched(*w.data, 1));
  ASSERT_TRUE(WaitHeard(&w.gate, 1));
  ASSERT_TRUE(w.Offer(milliseconds(10000)));

  std::this_thread::sleep_for(kCreditStale + std::chrono::seconds(1));
  for (int i = 1; i < w.spec.depth; ++i)
    ASSERT_TRUE(w.Offer(milliseconds(10000))) << "message " << i;
  EXPECT_FALSE(w.Offer(milliseconds(300))) << "the idle reader was forgotten";
}

}  // namespace
}  // namespace budvln::transport::internal
