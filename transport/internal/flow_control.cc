#include "transport/internal/flow_control.h"

#include <cstring>

#include "core/log.h"
#include "core/rng.h"

namespace budvln::transport::internal {

namespace {
uint64_t NewReaderId() {
  static std::atomic<uint64_t> counter{0};
  return MixSeed(static_cast<uint64_t>(Clock::now().time_since_epoch().count()),
                 counter.fetch_add(1) + 0x9E37);
}
}  // namespace

CreditSender::CreditSender(std::shared_ptr<DdsParticipant> participant, const TopicSpec& spec,
                           const std::string& partition)
    : depth_(spec.depth),
      reader_id_(NewReaderId()),
      writer_(CreateChunkWriter(std::move(participant), FlowTopic(spec, partition))) {
  refresher_ = std::thread([this] { RefreshLoop(); });
}

CreditSender::~CreditSender() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  refresh_cv_.notify_all();
  refresher_.join();
}

void CreditSender::Consumed(uint64_t stream, uint64_t message_id) {
  std::lock_guard<std::mutex> lock(mu_);
  consumed_[stream] = message_id;
  const uint64_t sent = last_sent_.count(stream) ? last_sent_[stream] : 0;
  if (message_id >= sent + std::max(1, depth_ / 2)) {
    Send();
  } else {
    refresh_cv_.notify_all();  // the refresh thread sends it within kCreditRefresh
  }
}

bool CreditSender::Unsent() const {
  for (const auto& [stream, id] : consumed_) {
    const auto sent = last_sent_.find(stream);
    if (sent == last_sent_.end() || sent->second != id) return true;
  }
  return false;
}

void CreditSender::Send() {
  payload_.resize(consumed_.size() * 16);
  size_t at = 0;
  for (const auto& [stream, id] : consumed_) {
    std::memcpy(payload_.data() + at, &stream, 8);
    std::memcpy(payload_.data() + at + 8, &id, 8);
    at += 16;
    last_sent_[stream] = id;
  }
  ChunkHeader h;
  h.stream_id = reader_id_;
  h.count = 1;
  h.message_size = payload_.size();
  writer_->Write(h, payload_);  // keep-last: never blocks
}

void CreditSender::RefreshLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  int matched = -1;
  auto last_send = Clock::now() - kCreditKeepAlive;  // the first pass says hello
  while (!stop_) {
    // Send only what a writer can use: credits it has not had, a hello for a
    // writer that just matched, or the keep-alive that keeps this reader live
    // for the writers (kCreditStale). The thread sleeps between those; an
    // earlier version sent every 20 ms whatever changed, 50 wakeups a second
    // in every process (docs/design.md, "Back-pressure").
    const int now_matched = writer_->Matched();
    if (now_matched != matched || Unsent() || Clock::now() - last_send >= kCreditKeepAlive) {
      Send();
      matched = now_matched;
      last_send = Clock::now();
    }
    // Wake for a credit not yet sent (then gather for kCreditRefresh, so a
    // burst of takes costs one sample), the next match check, or stop.
    refresh_cv_.wait_for(lock, kMatchPoll, [&] { return stop_ || Unsent(); });
    if (!stop_ && Unsent()) refresh_cv_.wait_for(lock, kCreditRefresh, [&] { return stop_; });
  }
}

FlowGate::FlowGate(std::shared_ptr<DdsParticipant> participant, const TopicSpec& spec,
                   uint64_t stream, const std::string& partition)
    : depth_(spec.depth), stream_(stream), matched_changed_(Clock::now()) {
  reader_ = CreateChunkReader(std::move(participant), FlowTopic(spec, partition), [this] {
    std::lock_guard<std::mutex> lock(signal_mu_);
    pending_ = true;
    cv_.notify_all();
  });
}

void FlowGate::Wake() {
  std::lock_guard<std::mutex> lock(signal_mu_);
  cv_.notify_all();
}

int FlowGate::ReadersHeard() {
  Poll();
  return static_cast<int>(readers_.size());
}

void FlowGate::Poll() {
  const auto now = Clock::now();
  while (reader_->TakeNext(&header_, &payload_)) {
    const auto [it, fresh] = readers_.try_emplace(header_.stream_id);
    ReaderCredit& c = it->second;
    if (fresh) c.base = last_requested_ > 0 ? last_requested_ - 1 : 0;
    c.seen = now;
    for (size_t at = 0; at + 16 <= payload_.size(); at += 16) {
      uint64_t stream, id;
      std::memcpy(&stream, payload_.data() + at, 8);
      std::memcpy(&id, payload_.data() + at + 8, 8);
      if (stream == stream_) {
        c.consumed = id;
        c.has_stream = true;
      }
    }
  }
  for (auto it = readers_.begin(); it != readers_.end();) {
    it = now - it->second.seen > kCreditStale ? readers_.erase(it) : std::next(it);
  }
}

bool FlowGate::Open(uint64_t message_id, int matched) {
  const auto now = Clock::now();
  if (matched != last_matched_) {
    // A reader's first credit may arrive before its data reader is matched
    // (the two topics are discovered independently); the messages sent
    // meanwhile never reach it, so a base taken then would shut the gate for
    // good once `depth` of them were sent. A reader that has taken nothing
    // yet therefore counts from the first message sent after a new match.
    if (matched > last_matched_) {
      for (auto& [id, c] : readers_) {
        if (!c.has_stream) c.base = std::max(c.base, message_id - 1);
      }
    }
    last_matched_ = matched;
    matched_changed_ = now;
  }
  // Wait for a credit from every matched reader, unless one has been silent
  // since the match count last changed for longer than the grace period
  // (a reader that died and is not yet unmatched).
  if (static_cast<int>(readers_.size()) < matched && now - matched_changed_ < kHelloGrace) {
    return false;
  }
  for (const auto& [id, c] : readers_) {
    const uint64_t consumed = c.has_stream ? std::max(c.consumed, c.base) : c.base;
    if (message_id > consumed + static_cast<uint64_t>(depth_)) return false;
  }
  return true;
}

FlowGate::Wait FlowGate::WaitOpen(uint64_t message_id, const DdsChunkWriter& data_writer,
                                  Deadline deadline, const std::atomic<bool>& closed) {
  last_requested_ = message_id;
  for (;;) {
    if (closed.load(std::memory_order_acquire)) return Wait::kClosed;
    {
      std::lock_guard<std::mutex> lock(signal_mu_);
      pending_ = false;
    }
    Poll();  // DDS calls: signal_mu_ not held
    const int matched_readers = data_writer.Matched();
    if (Open(message_id, matched_readers)) return Wait::kOpen;
    const auto now = Clock::now();
    if (now - last_report_ > std::chrono::seconds(5)) {
      last_report_ = now;
      for (const auto& [id, c] : readers_) {
        spdlog::debug(
            "flow: message {} waits on reader {:016x}: base {} consumed {} ({}), {} ms ago; "
            "{} matched",
            message_id, id, c.base, c.consumed, c.has_stream ? "stream" : "none",
            std::chrono::duration_cast<std::chrono::milliseconds>(now - c.seen).count(),
            matched_readers);
      }
    }
    if (now >= deadline) return Wait::kTimeout;
    // Credits notify; the slice bounds how late a stale reader is noticed.
    std::unique_lock<std::mutex> lock(signal_mu_);
    cv_.wait_until(lock, std::min(deadline, now + kCreditRefresh),
                   [&] { return pending_ || closed.load(std::memory_order_acquire); });
  }
}

}  // namespace budvln::transport::internal
