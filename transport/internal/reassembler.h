// Rebuilds whole messages from the chunks of many writer streams (DDS
// readers, dds_link.cc). Chunks of one stream arrive in order; a gap (a lost
// chunk on a keep-last or best-effort topic, or a writer that gave up on a
// message at its deadline) discards the partial message and counts it in
// incomplete(). Internal to transport/.
//
// Thread safety: not thread-safe; one per reader, used by its Take thread.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "transport/internal/dds_adapter.h"

namespace budvln::transport::internal {

class Reassembler {
 public:
  explicit Reassembler(size_t max_message_bytes) : max_bytes_(max_message_bytes) {}

  // Feeds one chunk whose payload is in *payload (may be swapped away). True
  // when it completed a message: the message is moved into *out.
  bool Feed(const ChunkHeader& h, std::vector<uint8_t>* payload, std::vector<uint8_t>* out);
  uint64_t incomplete() const { return incomplete_; }

 private:
  struct Partial {
    uint64_t message_id = 0;
    uint32_t count = 0, next = 0;
    bool broken = false;  // counted as incomplete; its remaining chunks are ignored
    std::vector<uint8_t> data;
  };
  void Discard(uint64_t stream);

  size_t max_bytes_;
  std::map<uint64_t, Partial> partial_;  // by stream id
  uint64_t incomplete_ = 0;
};

}  // namespace budvln::transport::internal
