#include "transport/dds_link.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <map>
#include <mutex>

#include "core/error.h"
#include "core/rng.h"
#include "transport/internal/dds_adapter.h"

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
  DdsWriter(std::shared_ptr<DdsParticipant> p, const TopicSpec& spec)
      : spec_(spec), w_(internal::CreateChunkWriter(std::move(p), spec)), stream_(NewStreamId()) {}

  WriteResult Write(std::span<const uint8_t> message, Deadline deadline) override {
    if (message.size() > spec_.max_message_bytes) return WriteResult::kTooLarge;
    const size_t cap = w_->ChunkCapacity();
    ChunkHeader h;
    h.stream_id = stream_;
    h.message_id = ++message_id_;
    h.count = static_cast<uint32_t>(std::max<size_t>(1, (message.size() + cap - 1) / cap));
    h.message_size = message.size();
    for (h.index = 0; h.index < h.count; ++h.index) {
      const size_t at = size_t{h.index} * cap;
      const auto chunk = message.subspan(at, std::min(cap, message.size() - at));
      for (;;) {
        if (closed_.load(std::memory_order_acquire)) return WriteResult::kClosed;
        if (w_->Write(h, chunk) == DdsChunkWriter::Result::kOk) break;
        // History full (keep-all): Fast DDS blocked max_blocking_time; retry.
        if (Clock::now() >= deadline) return WriteResult::kTimeout;
      }
    }
    return WriteResult::kOk;
  }
  int MatchedReaders() const override { return w_->Matched(); }
  void Close() override { closed_.store(true, std::memory_order_release); }

 private:
  const TopicSpec& spec_;
  std::unique_ptr<DdsChunkWriter> w_;
  const uint64_t stream_;
  uint64_t message_id_ = 0;
  std::atomic<bool> closed_{false};
};

// Rebuilds whole messages from the chunks of many writer streams.
class Reassembler {
 public:
  explicit Reassembler(size_t max_message_bytes) : max_bytes_(max_message_bytes) {}

  // Feeds one chunk; true when it completed a message, moved into *out.
  bool Feed(const ChunkHeader& h, std::vector<uint8_t>* payload, std::vector<uint8_t>* out) {
    const bool sane = h.count >= 1 && h.index < h.count && h.message_size <= max_bytes_ &&
                      payload->size() <= h.message_size;
    if (!sane) {
      ++incomplete_;
      return false;
    }
    if (h.count == 1) {
      Drop(h.stream_id);
      if (payload->size() != h.message_size) {
        ++incomplete_;
        return false;
      }
      out->swap(*payload);
      return true;
    }
    Partial& p = partial_[h.stream_id];
    if (h.index == 0) {
      if (!p.data.empty() || p.next != 0) ++incomplete_;  // an abandoned message
      p.message_id = h.message_id;
      p.count = h.count;
      p.next = 0;
      p.data.clear();
      p.data.reserve(h.message_size);
    } else if (p.message_id != h.message_id || p.next != h.index || p.count != h.count) {
      // A chunk was lost (keep-last / best-effort) or the writer gave up.
      if (p.next != 0) ++incomplete_;
      partial_.erase(h.stream_id);
      return false;
    }
    p.data.insert(p.data.end(), payload->begin(), payload->end());
    ++p.next;
    if (p.data.size() > h.message_size) {
      ++incomplete_;
      partial_.erase(h.stream_id);
      return false;
    }
    if (p.next < p.count) return false;
    const bool whole = p.data.size() == h.message_size;
    if (whole) out->swap(p.data);
    if (!whole) ++incomplete_;
    partial_.erase(h.stream_id);
    return whole;
  }
  uint64_t incomplete() const { return incomplete_; }

 private:
  struct Partial {
    uint64_t message_id = 0;
    uint32_t count = 0, next = 0;
    std::vector<uint8_t> data;
  };
  void Drop(uint64_t stream) {
    auto it = partial_.find(stream);
    if (it == partial_.end()) return;
    if (it->second.next != 0) ++incomplete_;
    partial_.erase(it);
  }

  size_t max_bytes_;
  std::map<uint64_t, Partial> partial_;
  uint64_t incomplete_ = 0;
};

class DdsReader final : public ByteReader {
 public:
  DdsReader(std::shared_ptr<DdsParticipant> p, const TopicSpec& spec)
      : assembler_(spec.max_message_bytes) {
    r_ = internal::CreateChunkReader(std::move(p), spec, [this] {
      std::lock_guard<std::mutex> lock(mu_);
      pending_ = true;
      cv_.notify_all();
    });
  }
  ~DdsReader() override { r_.reset(); }  // no callback runs after this

  ReadResult Take(std::vector<uint8_t>* out, Deadline deadline) override {
    ChunkHeader h;
    for (;;) {
      while (r_->TakeNext(&h, &payload_)) {
        if (assembler_.Feed(h, &payload_, out)) {
          incomplete_.store(assembler_.incomplete(), std::memory_order_relaxed);
          return ReadResult::kOk;
        }
      }
      incomplete_.store(assembler_.incomplete(), std::memory_order_relaxed);
      std::unique_lock<std::mutex> lock(mu_);
      if (closed_) return ReadResult::kClosed;
      if (!cv_.wait_until(lock, deadline, [&] { return pending_ || closed_; })) {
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
  std::mutex mu_;
  std::condition_variable cv_;
  bool pending_ = false;          // guarded by mu_: samples arrived since the last wait
  bool closed_ = false;           // guarded by mu_
  Reassembler assembler_;         // used by the Take thread only
  std::vector<uint8_t> payload_;  // used by the Take thread only
  std::atomic<uint64_t> incomplete_{0};
  std::unique_ptr<DdsChunkReader> r_;  // last member: destroyed first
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
    po.profiles_file = o.profiles_file;
    participant_ = internal::CreateParticipant(po);
  }
  std::unique_ptr<ByteWriter> OpenWriter(Topic topic) override {
    return std::make_unique<DdsWriter>(participant_, Spec(topic));
  }
  std::unique_ptr<ByteReader> OpenReader(Topic topic) override {
    return std::make_unique<DdsReader>(participant_, Spec(topic));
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
