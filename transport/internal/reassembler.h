// Rebuilds whole messages from the chunks of many writer streams (DDS
// readers, dds_link.cc). Chunks of one stream arrive in order; a gap (a lost
// chunk on a keep-last or best-effort topic, or a writer that gave up on a
// message at its deadline) discards the partial message and counts it in
// incomplete(). Internal to transport/.
//
// Memory is bounded whatever the peers send: at most `max_streams` streams
// are tracked at once (a new stream beyond that evicts the one fed least
// recently, its partial message counted incomplete), and a message is never
// larger than `max_message_bytes`: at most max_streams x max_message_bytes
// (64 x the topic's limit), and only as much as the peers actually send.
//
// Thread safety: not thread-safe; one per reader, used by its Take thread.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "transport/internal/dds_adapter.h"

namespace budvln::transport::internal {

class Reassembler {
 public:
  static constexpr size_t kDefaultMaxStreams = 64;
  explicit Reassembler(size_t max_message_bytes, size_t max_streams = kDefaultMaxStreams)
      : max_bytes_(max_message_bytes), max_streams_(std::max<size_t>(1, max_streams)) {}

  // Feeds one chunk whose payload is in *payload (may be swapped away). True
  // when it completed a message: the message is moved into *out.
  bool Feed(const ChunkHeader& h, std::vector<uint8_t>* payload, std::vector<uint8_t>* out);
  uint64_t incomplete() const { return incomplete_; }
  // Gives back a buffer a message was delivered in, once the caller is done
  // with it: the next multi-chunk message is assembled in it, so a reader
  // of large messages (weights) stops allocating (and page-faulting) a
  // fresh buffer per message.
  void Recycle(std::vector<uint8_t>&& buffer) {
    if (buffer.capacity() > spare_.capacity()) spare_ = std::move(buffer);
  }
  size_t streams() const { return partial_.size(); }  // tracked now

 private:
  struct Partial {
    uint64_t message_id = 0;
    uint32_t count = 0, next = 0;
    bool broken = false;  // counted as incomplete; its remaining chunks are ignored
    uint64_t fed = 0;     // when a chunk of this stream last arrived (feed count)
    std::vector<uint8_t> data;
  };
  void Discard(uint64_t stream);
  // The stream's entry, made (evicting the stalest if the map is full) if new.
  Partial& Stream(uint64_t stream);

  size_t max_bytes_;
  size_t max_streams_;
  std::vector<uint8_t> spare_;  // Recycle()d, for the next message
  uint64_t feeds_ = 0;
  std::map<uint64_t, Partial> partial_;  // by stream id
  uint64_t incomplete_ = 0;
};

}  // namespace budvln::transport::internal
