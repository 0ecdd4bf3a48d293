#include "transport/dds_link.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "core/log.h"
#include "core/rng.h"
#include "transport/internal/dds_adapter.h"
#include "transport/internal/flow_control.h"
#include "transport/internal/reassembler.h"
#include "transport/internal/wait.h"

namespace budvln::transport {
namespace {

using internal::ChunkHeader;
using internal::DdsChunkReader;
using internal::DdsChunkWriter;
using internal::DdsParticipant;

// A random id per writer so readers can tell the chunk streams apart.
uint64_t NewStreamId() {
  static std::atomic<uint64_t> counter{0};
  const uint64_t t = static_cast<uint64_t>(Clock::now().time_since_epoch().count());
  return MixSeed(MixSeed(t, reinterpret_cast<uintptr_t>(&counter)), counter.fetch_add(1));
}

class DdsWriter final : public ByteWriter {
 public:
  DdsWriter(const std::shared_ptr<DdsParticipant>& p, const TopicSpec& spec,
            const std::string& partition)
      : spec_(spec),
        stream_(NewStreamId()),
        w_(internal::CreateChunkWriter(p, internal::DataTopic(spec, partition))) {
    if (spec.keep_all) gate_ = std::make_unique<internal::FlowGate>(p, spec, stream_, partition);
  }

  WriteResult Write(std::span<const uint8_t> message, Deadline deadline) override {
    if (message.size() > spec_.max_message_bytes) return WriteResult::kTooLarge;
    const size_t cap = w_->ChunkCapacity();
    ChunkHeader h;
    h.stream_id = stream_;
    h.message_id = message_id_ + 1;
    h.count = static_cast<uint32_t>(std::max<size_t>(1, (message.size() + cap - 1) / cap));
    h.message_size = message.size();
    // A keep-all message with no matched reader reaches nobody: do not put it
    // in the DDS history at all. (Measured: a writer filling its data-sharing
    // pool at full rate while a reader was half-way through matching left that
    // reader stuck with nothing; writing only once matched avoids it.)
    if (gate_ && w_->Matched() == 0) {
      ++message_id_;
      return WriteResult::kOk;
    }
    if (gate_) {
      switch (gate_->WaitOpen(h.message_id, *w_, deadline, closed_)) {
        case internal::FlowGate::Wait::kOpen:
          break;
        case internal::FlowGate::Wait::kTimeout:
          return WriteResult::kTimeout;
        case internal::FlowGate::Wait::kClosed:
          return WriteResult::kClosed;
      }
    }
    for (h.index = 0; h.index < h.count; ++h.index) {
      const size_t at = size_t{h.index} * cap;
      const auto chunk = message.subspan(at, std::min(cap, message.size() - at));
      for (;;) {
        if (closed_.load(std::memory_order_acquire)) return WriteResult::kClosed;
        if (w_->Write(h, chunk) == DdsChunkWriter::Result::kOk) break;
        // Writer history full (Fast DDS blocked max_blocking_time), e.g.
        // while a reader that died is still matched and never acknowledges:
        // retry until the deadline. Nothing sent yet: the next attempt reuses
        // this message id, so the ids readers credit stay contiguous (burning
        // an id per failed attempt starved the credit window: after `depth`
        // of them no reader could ever consume enough). A prefix sent: the id
        // is spent and readers discard the prefix.
        if (Clock::now() >= deadline) {
          if (h.index > 0) message_id_ = h.message_id;
          return WriteResult::kTimeout;
        }
        // Fast DDS 2.9 can return at once rather than block: do not spin.
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        if (Clock::now() - last_full_report_ > std::chrono::seconds(5)) {
          last_full_report_ = Clock::now();
          spdlog::debug(
              "{}: DDS history full (message {}, {} matched readers): a matched reader "
              "is not acknowledging",
              spec_.name, h.message_id, w_->Matched());
        }
      }
    }
    message_id_ = h.message_id;
    return WriteResult::kOk;
  }
  int MatchedReaders() const override { return w_->Matched(); }
  bool Flush(Deadline deadline) override {
    return w_->WaitAcknowledged(std::max(Clock::duration::zero(), deadline - Clock::now()));
  }
  void Close() override {
    closed_.store(true, std::memory_order_release);
    if (gate_) gate_->Wake();
  }

 private:
  const TopicSpec& spec_;
  const uint64_t stream_;
  std::unique_ptr<DdsChunkWriter> w_;
  std::unique_ptr<internal::FlowGate> gate_;  // keep-all topics only
  uint64_t message_id_ = 0;                   // the last message started
  Clock::time_point last_full_report_{};      // debug log of a full history
  std::atomic<bool> closed_{false};
};

class DdsReader final : public ByteReader {
 public:
  DdsReader(const std::shared_ptr<DdsParticipant>& p, const TopicSpec& spec,
            const std::string& partition)
      : spec_(spec), assembler_(spec.max_message_bytes) {
    r_ = internal::CreateChunkReader(p, internal::DataTopic(spec, partition), [this] {
      std::lock_guard<std::mutex> lock(mu_);
      pending_ = true;
      cv_.notify_all();
    });
    // After the data reader, so its discovery starts first (the gate copes
    // with either order: flow_control.h).
    if (spec.keep_all) credits_ = std::make_unique<internal::CreditSender>(p, spec, partition);
  }
  ~DdsReader() override { r_.reset(); }  // no callback runs after this

  ReadResult Take(std::vector<uint8_t>* out, Deadline deadline) override {
    for (;;) {
      Drain();
      if (!ready_.empty()) {
        Ready& m = ready_.front();
        out->swap(m.bytes);
        if (credits_) credits_->Consumed(m.stream, m.message);
        assembler_.Recycle(std::move(m.bytes));  // the caller's previous buffer
        ready_.pop_front();
        return ReadResult::kOk;
      }
      std::unique_lock<std::mutex> lock(mu_);
      if (closed_) return ReadResult::kClosed;
      if (!internal::WaitUntil(cv_, lock, deadline, [&] { return pending_ || closed_; })) {
        return ReadResult::kTimeout;
      }
      if (closed_) return ReadResult::kClosed;
      pending_ = false;
    }
  }
  int MatchedWriters() const override { return r_->Matched(); }
  uint64_t incomplete() const override { return incomplete_.load(std::memory_order_relaxed); }
  void Close() override {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
    cv_.notify_all();
  }

 private:
  struct Ready {
    std::vector<uint8_t> bytes;
    uint64_t stream = 0, message = 0;
  };

  // Moves arrived chunks into ready_. Keep-all topics stop at the first whole
  // message; keep-last topics drain everything and keep the newest `depth`
  // whole messages, so a late joiner of weights sees the latest version, not
  // the writer's whole backlog.
  void Drain() {
    const bool keep_all = spec_.keep_all;
    while ((!keep_all || ready_.empty()) && r_->TakeNext(&header_, &payload_)) {
      Ready m;
      if (!assembler_.Feed(header_, &payload_, &m.bytes)) continue;
      m.stream = header_.stream_id;
      m.message = header_.message_id;
      ready_.push_back(std::move(m));
      if (!keep_all && ready_.size() > static_cast<size_t>(spec_.depth)) ready_.pop_front();
    }
    incomplete_.store(assembler_.incomplete(), std::memory_order_relaxed);
  }

  const TopicSpec& spec_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool pending_ = false;  // guarded by mu_: samples arrived since the last wait
  bool closed_ = false;   // guarded by mu_
  // Used by the Take thread only:
  ChunkHeader header_;
  std::vector<uint8_t> payload_;
  std::deque<Ready> ready_;
  internal::Reassembler assembler_;
  std::atomic<uint64_t> incomplete_{0};
  std::unique_ptr<internal::CreditSender> credits_;  // keep-all topics only
  std::unique_ptr<DdsChunkReader> r_;                // last member: destroyed first
};

class DdsLink final : public Link {
 public:
  explicit DdsLink(const DdsOptions& o) {
    if (o.domain_id < 0 || o.domain_id > 232) {
      Fail("transport.domain_id: {} is outside the DDS range [0, 232]", o.domain_id);
    }
    internal::ParticipantOptions po;
    po.domain_id = o.domain_id;
    po.profile = o.profile;
    po.name = o.participant_name;
    po.interfaces = o.interfaces;
    po.discovery_servers = o.discovery_servers;
    po.initial_peers = o.initial_peers;
    po.shared_memory = o.shared_memory;
    po.security = o.security;
    po.profiles_file = o.profiles_file;
    participant_ = internal::CreateParticipant(po);
  }
  std::unique_ptr<ByteWriter> OpenWriter(Topic topic, const std::string& partition) override {
    BUDVLN_CHECK(!partition.empty());
    return std::make_unique<DdsWriter>(participant_, Spec(topic), partition);
  }
  std::unique_ptr<ByteReader> OpenReader(Topic topic, const std::string& partition) override {
    BUDVLN_CHECK(!partition.empty());
    return std::make_unique<DdsReader>(participant_, Spec(topic), partition);
  }
  std::string_view backend() const override { return "dds"; }

 private:
  std::shared_ptr<DdsParticipant> participant_;
};

}  // namespace

std::unique_ptr<Link> MakeDdsLink(const DdsOptions& options) {
  return std::make_unique<DdsLink>(options);
}

}  // namespace budvln::transport
