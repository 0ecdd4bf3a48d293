#include "transport/internal/reassembler.h"

namespace budvln::transport::internal {

void Reassembler::Discard(uint64_t stream) {
  auto it = partial_.find(stream);
  if (it == partial_.end()) return;
  if (!it->second.broken && it->second.next != 0) ++incomplete_;
  partial_.erase(it);
}

Reassembler::Partial& Reassembler::Stream(uint64_t stream) {
  auto it = partial_.find(stream);
  if (it == partial_.end()) {
    if (partial_.size() >= max_streams_) {
      auto stalest = partial_.begin();
      for (auto s = partial_.begin(); s != partial_.end(); ++s) {
        if (s->second.fed < stalest->second.fed) stalest = s;
      }
      Discard(stalest->first);
    }
    it = partial_.try_emplace(stream).first;
  }
  it->second.fed = ++feeds_;
  return it->second;
}

bool Reassembler::Feed(const ChunkHeader& h, std::vector<uint8_t>* payload,
                       std::vector<uint8_t>* out) {
  const bool sane = h.count >= 1 && h.index < h.count && h.message_size <= max_bytes_ &&
                    payload->size() <= h.message_size;
  if (sane && h.count == 1) {
    Discard(h.stream_id);
    if (payload->size() == h.message_size) {
      out->swap(*payload);
      return true;
    }
  }
  if (sane && h.count > 1 && h.index == 0) {
    Discard(h.stream_id);  // a message abandoned by its writer, if any
    Partial& p = Stream(h.stream_id);
    p.message_id = h.message_id;
    p.count = h.count;
    p.data.swap(spare_);
    p.data.clear();
    p.data.reserve(h.message_size);
  }
  Partial& p = Stream(h.stream_id);
  const bool fits = sane && h.count > 1 && p.message_id == h.message_id && !p.broken &&
                    p.next == h.index && p.count == h.count &&
                    p.data.size() + payload->size() <= h.message_size;
  if (!fits) {
    // A lost chunk, a message whose start never arrived, or a bad header:
    // count the message once and ignore the rest of its chunks.
    if (!(p.broken && p.message_id == h.message_id)) ++incomplete_;
    p = Partial{};
    p.message_id = h.message_id;
    p.broken = true;
    p.fed = feeds_;
    return false;
  }
  p.data.insert(p.data.end(), payload->begin(), payload->end());
  if (++p.next < p.count) return false;
  const bool whole = p.data.size() == h.message_size;
  if (whole) out->swap(p.data);
  if (!whole) ++incomplete_;
  partial_.erase(h.stream_id);
  return whole;
}

}  // namespace budvln::transport::internal
