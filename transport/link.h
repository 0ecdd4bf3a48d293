// The byte-level seam between the typed endpoints (endpoints.h) and a
// transport implementation: Fast DDS (dds_link.h) or the in-memory twin
// (memory_link.h). A Link is one process's attachment to a domain; it opens
// byte writers and readers of whole encoded messages on the topics of
// topics.h, with the semantics written there. Implementations split and
// reassemble messages as they need; callers always see whole messages.
//
// Partitions (the DDS mechanism): every endpoint is opened in one partition,
// a name or a pattern (fnmatch(3) wildcards: '*', '?', '[...]'); a writer
// and a reader meet only when their partitions match, i.e. are equal or one
// is a pattern the other's name matches. Endpoints of other partitions are
// invisible: never matched, never counted, never handed a message, as if on
// another domain. Runs use one partition each (transport.h, RunPartition).
//
// Ownership: endpoints keep what they need of their Link alive (shared
// state), so endpoints and Links may be destroyed in any order. Destroying an
// endpoint unmatches it from its peers.
//
// Thread safety: a Link may open endpoints from any thread. One thread at a
// time may call Write / Take on an endpoint; Close() and the matched counts
// may be called from any thread at any time.
//
// Shutdown: Close() makes a blocked Write or Take return kClosed promptly
// (within the implementation's blocking slice, <= 100 ms for DDS) and every
// later call return kClosed. Then destroy the endpoint.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "transport/topics.h"

namespace budvln::transport {

using Clock = std::chrono::steady_clock;
using Deadline = Clock::time_point;

inline Deadline After(std::chrono::milliseconds timeout) { return Clock::now() + timeout; }

enum class WriteResult : uint8_t {
  kOk = 0,    // the whole message was handed to the transport
  kTimeout,   // a keep-all topic's queues stayed full until the deadline;
              // the message was not delivered (readers discard any part
              // of it that left): retry it
  kClosed,    // Close() was called
  kTooLarge,  // larger than the topic's max_message_bytes; never deliverable
};

enum class ReadResult : uint8_t { kOk = 0, kTimeout, kClosed };

class ByteWriter {
 public:
  virtual ~ByteWriter() = default;
  // Sends one message. Keep-all topics block while the readers' queues are
  // full, up to `deadline`; keep-last topics never block. With no matched
  // reader a volatile message reaches nobody (kOk); use WaitForReaders first.
  virtual WriteResult Write(std::span<const uint8_t> message, Deadline deadline) = 0;
  virtual int MatchedReaders() const = 0;
  // True once every matched reader has received (not necessarily taken)
  // every message written so far; false at the deadline. Call it before
  // destroying a writer whose last messages must not be lost: destroying a
  // writer drops what is still in flight.
  virtual bool Flush(Deadline deadline) = 0;
  // True once at least n readers are matched; false at the deadline.
  bool WaitForReaders(int n, Deadline deadline) const;
  virtual void Close() = 0;
};

class ByteReader {
 public:
  virtual ~ByteReader() = default;
  // The next whole message into *out (replacing its contents), in the order
  // each writer wrote them. Blocks until one arrives, the deadline, or Close().
  // The bytes are not validated here (endpoints.h does that).
  virtual ReadResult Take(std::vector<uint8_t>* out, Deadline deadline) = 0;
  virtual int MatchedWriters() const = 0;
  // Messages of which only some chunks arrived, discarded (always 0 for
  // transports that do not chunk).
  virtual uint64_t incomplete() const = 0;
  bool WaitForWriters(int n, Deadline deadline) const;
  virtual void Close() = 0;
};

// Whether endpoints in partitions `a` and `b` meet (see the top of this file).
bool PartitionsMatch(const std::string& a, const std::string& b);

class Link {
 public:
  virtual ~Link() = default;
  // `partition` must not be empty. Throws Error when the endpoint cannot be
  // made (DDS: e.g. not granted by the security permissions).
  virtual std::unique_ptr<ByteWriter> OpenWriter(Topic topic, const std::string& partition) = 0;
  virtual std::unique_ptr<ByteReader> OpenReader(Topic topic, const std::string& partition) = 0;
  // "dds" or "memory".
  virtual std::string_view backend() const = 0;
};

}  // namespace budvln::transport
