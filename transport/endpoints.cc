#include "transport/endpoints.h"

#include <type_traits>

#include "core/error.h"
#include "transport/codec.h"

namespace budvln::transport {

uint64_t ReaderStats::total_rejected() const {
  uint64_t n = 0;
  for (uint64_t c : rejected) n += c;
  return n;
}

template <typename R>
Writer<R>::Writer(std::unique_ptr<ByteWriter> bytes, const RunId& run)
    : bytes_(std::move(bytes)), run_(run) {
  BUDVLN_CHECK(run_.valid());
}

template <typename R>
WriteResult Writer<R>::Write(const R& record, Deadline deadline) {
  Encode(record, run_, &scratch_);
  return bytes_->Write(scratch_, deadline);
}

template <typename R>
Reader<R>::Reader(std::unique_ptr<ByteReader> bytes, const RunId& run)
    : bytes_(std::move(bytes)), run_(run) {}

RejectCounts SumRejected(std::initializer_list<ReaderStats> readers) {
  RejectCounts n{};
  for (const ReaderStats& r : readers) {
    for (int i = 0; i < kNumRejectReasons; ++i) n[i] += r.rejected[i];
  }
  return n;
}

template <typename R>
typename Reader<R>::Version Reader<R>::CheckVersion(const R& record) {
  if constexpr (std::is_same_v<R, Weights>) {
    // The learner re-sends its weights while a round stalls: the version
    // delivered last, again, is a duplicate, not a bad sample.
    if (have_version_ && record.version == last_version_) return Version::kDuplicate;
    if (have_version_ && record.version < last_version_) return Version::kBad;
    have_version_ = true;
    last_version_ = record.version;
  } else if constexpr (std::is_same_v<R, Rollout>) {
    if (record.policy_version > max_policy_version_.load()) return Version::kBad;
  }
  return Version::kOk;
}

template <typename R>
ReadResult Reader<R>::Take(R* out, Deadline deadline) {
  for (;;) {
    const ReadResult r = bytes_->Take(&scratch_, deadline);
    if (r != ReadResult::kOk) return r;
    std::optional<RejectReason> why;
    // Another run's message is not decoded at all (a zero run id is left to
    // Decode, which calls it malformed).
    const std::optional<RunId> run = PeekRun(scratch_);
    if (run_.valid() && run && run->valid() && *run != run_) why = RejectReason::kForeignRun;
    RunId decoded_run;
    if (!why) why = Decode(scratch_, out, &decoded_run);
    if (!why) {
      const Version v = CheckVersion(*out);
      if (v == Version::kDuplicate) continue;
      if (v == Version::kBad) why = RejectReason::kBadPolicyVersion;
    }
    if (!why) {
      last_run_ = decoded_run;
      delivered_.fetch_add(1, std::memory_order_relaxed);
      return ReadResult::kOk;
    }
    rejected_[static_cast<int>(*why)].fetch_add(1, std::memory_order_relaxed);
  }
}

template <typename R>
ReaderStats Reader<R>::stats() const {
  ReaderStats s;
  s.delivered = delivered_.load(std::memory_order_relaxed);
  for (int i = 0; i < kNumRejectReasons; ++i) {
    s.rejected[i] = rejected_[i].load(std::memory_order_relaxed);
  }
  s.rejected[static_cast<int>(RejectReason::kIncomplete)] += bytes_->incomplete();
  return s;
}

template class Writer<Task>;
template class Writer<Rollout>;
template class Writer<Weights>;
template class Writer<Status>;
template class Writer<Control>;
template class Reader<Task>;
template class Reader<Rollout>;
template class Reader<Weights>;
template class Reader<Status>;
template class Reader<Control>;

}  // namespace budvln::transport
