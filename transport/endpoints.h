// Typed writers and readers of records, over any Link (link.h).
//
//   Writer<R>::Write(record)  encode (codec.h) as a message of the writer's
//                             run -> ByteWriter::Write
//   Reader<R>::Take(&record)  ByteReader::Take -> run check, validate +
//                             decode -> record; a bad sample is dropped,
//                             counted by reason, and Take goes on waiting for
//                             a good one
//
// Runs: a Writer stamps every message with its run id (core/run_id.h). A
// Reader of a run delivers only that run's messages: another run's is
// dropped and counted as kForeignRun (the partitions of transport.h keep
// them off the wire; this catches what a peer writes into the partition
// anyway). A Reader made for no run (an invalid RunId) delivers every run's
// messages and says whose each was (last_run()): an actor that has not yet
// chosen a run listens for learners that way.
//
// Validation is the same for every implementation. On top of codec.h's
// checks, Reader<Weights> drops weights whose version is older than the
// last it delivered, and Reader<Rollout> drops rollouts whose policy_version
// is above set_max_policy_version() (both counted as kBadPolicyVersion);
// the last delivered weights version again is a re-send, dropped uncounted.
//
// Thread safety: one thread at a time may call Write (Writer) or Take
// (Reader). stats(), Close(), the matched counts and set_max_policy_version()
// may be called from any thread.
//
// Blocking and shutdown: Write blocks only on keep-all topics whose readers
// are full, until the deadline (kTimeout: not delivered, retry). Take blocks
// until a valid record, the deadline (kTimeout) or Close() (kClosed). Close()
// unblocks both promptly; destroy endpoints after the threads using them
// have returned.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <vector>

#include "core/records.h"
#include "core/run_id.h"
#include "transport/link.h"
#include "transport/reject.h"

namespace budvln::transport {

struct ReaderStats {
  uint64_t delivered = 0;   // records handed to the caller
  RejectCounts rejected{};  // dropped samples by RejectReason (kIncomplete included)
  uint64_t total_rejected() const;
};

// The rejected counts of several readers, summed by reason.
RejectCounts SumRejected(std::initializer_list<ReaderStats> readers);

template <typename R>
class Writer {
 public:
  // `run` must be valid.
  Writer(std::unique_ptr<ByteWriter> bytes, const RunId& run);
  // Encodes and sends one record (see ByteWriter::Write).
  WriteResult Write(const R& record, Deadline deadline);
  WriteResult Write(const R& record, std::chrono::milliseconds timeout) {
    return Write(record, After(timeout));
  }
  int MatchedReaders() const { return bytes_->MatchedReaders(); }
  // See ByteWriter::Flush: call before destroying a writer at shutdown.
  bool Flush(Deadline deadline) { return bytes_->Flush(deadline); }
  bool WaitForReaders(int n, Deadline deadline) const {
    return bytes_->WaitForReaders(n, deadline);
  }
  void Close() { bytes_->Close(); }
  // The byte-level writer, for sending raw (possibly malformed) bytes in tests.
  ByteWriter& bytes() { return *bytes_; }

 private:
  std::unique_ptr<ByteWriter> bytes_;
  const RunId run_;
  std::vector<uint8_t> scratch_;  // encoding buffer, reused
};

template <typename R>
class Reader {
 public:
  // `run`: the run whose messages it delivers; invalid (RunId{}): every run's.
  Reader(std::unique_ptr<ByteReader> bytes, const RunId& run);
  // The next valid record into *out. *out is unspecified unless kOk.
  ReadResult Take(R* out, Deadline deadline);
  ReadResult Take(R* out, std::chrono::milliseconds timeout) { return Take(out, After(timeout)); }
  ReaderStats stats() const;
  int MatchedWriters() const { return bytes_->MatchedWriters(); }
  bool WaitForWriters(int n, Deadline deadline) const {
    return bytes_->WaitForWriters(n, deadline);
  }
  void Close() { bytes_->Close(); }
  // The run of the record the last kOk Take() delivered (the Take thread only).
  const RunId& last_run() const { return last_run_; }
  // Rollouts only: drop rollouts claiming a policy version above `v`.
  void set_max_policy_version(uint64_t v) { max_policy_version_.store(v); }
  // Weights only: accept any version next (the learner restarted from a
  // checkpoint, so versions start again below the last delivered). Call
  // from the thread that calls Take().
  void ForgetVersion() { have_version_ = false; }

 private:
  // The stateful version checks of a decoded record (see the top of this
  // file): kBad is counted as kBadPolicyVersion, kDuplicate dropped uncounted.
  enum class Version : uint8_t { kOk, kDuplicate, kBad };
  Version CheckVersion(const R& record);

  std::unique_ptr<ByteReader> bytes_;
  const RunId run_;               // invalid: any run
  RunId last_run_;                // Take thread only
  std::vector<uint8_t> scratch_;  // received bytes, reused
  std::atomic<uint64_t> delivered_{0};
  std::array<std::atomic<uint64_t>, kNumRejectReasons> rejected_{};
  std::atomic<uint64_t> max_policy_version_{UINT64_MAX};
  bool have_version_ = false;  // Weights: a version was delivered (Take thread only)
  uint64_t last_version_ = 0;  // Weights: the last delivered version (Take thread only)
};

extern template class Writer<Task>;
extern template class Writer<Rollout>;
extern template class Writer<Weights>;
extern template class Writer<Status>;
extern template class Writer<Control>;
extern template class Reader<Task>;
extern template class Reader<Rollout>;
extern template class Reader<Weights>;
extern template class Reader<Status>;
extern template class Reader<Control>;

}  // namespace budvln::transport
