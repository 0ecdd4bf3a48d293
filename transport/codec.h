// The wire format of records: compact, little-endian, one contiguous buffer
// per record, the same bytes over Fast DDS and the in-memory twin.
//
//   header  u32 magic "BVLN" | u16 schema version | u8 topic | u8 reserved (0)
//           | u64 run id hi | u64 run id lo   (the run the message belongs to)
//   body    the record's fields in declaration order; strings and arrays as a
//           u32 count and the raw elements; a trajectory's steps as columns
//           (actions, labels, collisions, log-probabilities, poses) and its
//           observations as one block, so pixels cross in one memcpy.
//
// Decode validates before it fills the record: header (a zero run id is
// malformed: core/run_id.h), schema version, every
// size against the limits below and against the declared shapes, finite
// numbers, enum ranges, and that nothing is left over. A failure returns the
// reason (and leaves *out unspecified); it never throws or aborts, whatever
// the bytes. Policy-version sanity needs state and is checked by the typed
// readers (endpoints.h).
//
// Thread safety: free functions, reentrant.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/records.h"
#include "core/run_id.h"
#include "transport/reject.h"
#include "transport/topics.h"

namespace budvln::transport {

inline constexpr uint32_t kWireMagic = 0x4E4C5642;  // "BVLN" read little-endian
// 2: Status carries the actor's counters; 3: weights carry their publish
// time and Status the broadcast latency; 4: Status counts rejected samples
// by reason and the weight versions the actor skipped, Task its evaluation
// ablation (Task::blind); 5: the run id in every header, Control the run's
// name and its learner, Status one more reject reason (foreign_run); 6: Task
// the DAgger expert.
inline constexpr uint16_t kWireVersion = 6;
inline constexpr size_t kWireHeaderBytes = 24;

// Limits a decoded record must respect (beyond the topic's message size).
struct WireLimits {
  static constexpr size_t kMaxString = 4096;
  static constexpr size_t kMaxTrajectories = 64;
  static constexpr size_t kMaxSteps = 100000;
  static constexpr int32_t kMaxImageSide = 4096;
  static constexpr int32_t kMaxFeatureDim = 1 << 16;
};

// Appends nothing: *out is replaced by the encoding of the record as a
// message of run `run` (which must be valid).
void Encode(const Task& r, const RunId& run, std::vector<uint8_t>* out);
void Encode(const Rollout& r, const RunId& run, std::vector<uint8_t>* out);
void Encode(const Weights& r, const RunId& run, std::vector<uint8_t>* out);
void Encode(const Status& r, const RunId& run, std::vector<uint8_t>* out);
void Encode(const Control& r, const RunId& run, std::vector<uint8_t>* out);

// std::nullopt on success (and *run, when given, is the message's run);
// else why the bytes are not a valid record.
std::optional<RejectReason> Decode(std::span<const uint8_t> in, Task* out, RunId* run = nullptr);
std::optional<RejectReason> Decode(std::span<const uint8_t> in, Rollout* out, RunId* run = nullptr);
std::optional<RejectReason> Decode(std::span<const uint8_t> in, Weights* out, RunId* run = nullptr);
std::optional<RejectReason> Decode(std::span<const uint8_t> in, Status* out, RunId* run = nullptr);
std::optional<RejectReason> Decode(std::span<const uint8_t> in, Control* out, RunId* run = nullptr);

// The topic named in a buffer's header, if it has a well-formed header.
std::optional<Topic> PeekTopic(std::span<const uint8_t> in);
// The run id of a buffer's header, if it has this build's magic and schema
// version and is long enough to hold one (nothing else is validated, and
// the id may be zero): readers drop another run's messages before decoding
// their bodies.
std::optional<RunId> PeekRun(std::span<const uint8_t> in);

}  // namespace budvln::transport
