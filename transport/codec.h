// The wire format of records: compact, little-endian, one contiguous buffer
// per record, the same bytes over Fast DDS and the in-memory twin.
//
//   header  u32 magic "BVLN" | u16 schema version | u8 topic | u8 reserved (0)
//           | u64 run id hi | u64 run id lo   (the run the message belongs to)
//   body    the record's members in the order of its field list
//           (core/records.h, ForEachField): numbers raw (a bool as one byte,
//           0 or 1), enums as one byte, fixed arrays element by element,
//           strings and vectors of plain values as a u32 count and the raw
//           elements (so pixels cross in one memcpy), nested records member
//           by member, vectors of records as a u32 count and each record,
//           except a trajectory's steps, which go by column (all actions,
//           then all labels, and so on).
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
// The layout's version: it changes whenever a record's field list does, and
// a message of another version is rejected (kWrongVersion).
inline constexpr uint16_t kWireVersion = 7;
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
