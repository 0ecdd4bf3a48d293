#include "learner/dagger.h"

#include <cstring>
#include <numeric>
#include <span>

#include "core/error.h"
#include "core/rng.h"
#include "transport/codec.h"

namespace budvln::learner {

DaggerAggregate::DaggerAggregate(size_t budget_bytes, const RunId& run)
    : budget_(budget_bytes), run_(run) {}

void DaggerAggregate::Add(const std::vector<Rollout>& rollouts) {
  std::vector<uint8_t> encoded;
  for (const Rollout& r : rollouts) {
    if (r.kind != RolloutKind::kDagger || r.trajectories.empty()) continue;
    transport::Encode(r, run_, &encoded);
    items_.push_back({r, encoded.size()});
    bytes_ += encoded.size();
  }
  Evict();
}

void DaggerAggregate::Evict() {
  while (bytes_ > budget_ && items_.size() > 1) {
    bytes_ -= items_.front().bytes;
    items_.pop_front();
    ++evicted_;
  }
}

std::vector<std::vector<Rollout>> DaggerAggregate::Epoch(uint64_t seed, int per_batch) const {
  std::vector<size_t> order(items_.size());
  std::iota(order.begin(), order.end(), size_t{0});
  Rng rng(seed);
  rng.Shuffle(order.begin(), order.end());
  std::vector<std::vector<Rollout>> batches;
  const size_t k = static_cast<size_t>(std::max(1, per_batch));
  for (size_t at = 0; at < order.size(); at += k) {
    auto& batch = batches.emplace_back();
    for (size_t i = at; i < std::min(order.size(), at + k); ++i) {
      batch.push_back(items_[order[i]].rollout);
    }
  }
  return batches;
}

// Blob: u64 evicted, u64 count, then per rollout u64 length + encoding.
std::string DaggerAggregate::Serialize() const {
  std::string blob;
  auto put = [&](uint64_t v) { blob.append(reinterpret_cast<const char*>(&v), 8); };
  put(evicted_);
  put(items_.size());
  std::vector<uint8_t> encoded;
  for (const Item& item : items_) {
    transport::Encode(item.rollout, run_, &encoded);
    put(encoded.size());
    blob.append(reinterpret_cast<const char*>(encoded.data()), encoded.size());
  }
  return blob;
}

void DaggerAggregate::Restore(std::string_view blob, const std::string& source) {
  size_t at = 0;
  auto get = [&](const char* what) {
    if (blob.size() - at < 8) Fail("{}: truncated at byte {} ({})", source, at, what);
    uint64_t v;
    std::memcpy(&v, blob.data() + at, 8);
    at += 8;
    return v;
  };
  std::deque<Item> items;
  size_t bytes = 0;
  const uint64_t evicted = get("evicted count");
  const uint64_t count = get("rollout count");
  for (uint64_t i = 0; i < count; ++i) {
    const uint64_t n = get("rollout length");
    if (blob.size() - at < n) Fail("{}: rollout {} truncated at byte {}", source, i, at);
    Rollout r;
    const auto bytes_of = std::span(reinterpret_cast<const uint8_t*>(blob.data() + at), n);
    if (const auto reject = transport::Decode(bytes_of, &r)) {
      Fail("{}: rollout {} is invalid ({})", source, i, transport::RejectReasonName(*reject));
    }
    at += n;
    bytes += n;
    items.push_back({std::move(r), n});
  }
  if (at != blob.size()) Fail("{}: {} trailing bytes", source, blob.size() - at);
  items_ = std::move(items);
  bytes_ = bytes;
  evicted_ = evicted;
}

}  // namespace budvln::learner
