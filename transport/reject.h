// Why a received sample was dropped instead of becoming a record.
//
// Every reader (Fast DDS or in-memory) validates each sample before decoding
// it into a record; a sample that fails is dropped and counted under one of
// these reasons (ReaderStats), never a crash or a stall.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "core/records.h"

namespace budvln::transport {

enum class RejectReason : uint8_t {
  kBadHeader = 0,     // wrong magic, a record kind other than the topic's, or
                      // a zero run id
  kWrongVersion,      // wire schema version this build does not speak
  kTruncated,         // shorter than its own declared sizes
  kOversized,         // larger than the topic's limit, a count beyond a limit,
                      // or bytes left over after the record
  kShapeMismatch,     // sizes disagree with the declared shapes
  kNonFinite,         // NaN (or an infinity where none is allowed)
  kBadEnum,           // an enum value outside its range
  kBadPolicyVersion,  // weights not newer than the last delivered, or a rollout
                      // from a policy version newer than the learner published
  kIncomplete,        // a chunked message whose chunks did not all arrive
  kForeignRun,        // a well-formed message of another run than the reader's
                      // (the DDS partitions keep those off the wire: this
                      // counts only a peer that writes into the run's partition)
};
// core/records.h sizes Status::rejected_samples by kNumRejectReasons.
static_assert(static_cast<int>(RejectReason::kForeignRun) + 1 == kNumRejectReasons);

// Stable lower-case name, e.g. "non_finite" (used in metrics lines and logs).
std::string_view RejectReasonName(RejectReason reason);

// Rejected-sample counters indexed by RejectReason.
using RejectCounts = std::array<uint64_t, kNumRejectReasons>;

}  // namespace budvln::transport
