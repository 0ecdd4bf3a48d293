// The identity of one training run: a random 128-bit id made when its run
// directory is created (RunDir keeps it in <run>/run_id, and --resume reuses
// it), carried in the header of every message of the run (transport/codec.h)
// and naming the DDS partition its endpoints use (transport/transport.h).
// A learner accepts only messages of its run; an actor accepts them only
// from the run it is bound to. The all-zero id is nobody's run: it never
// appears on the wire (a message carrying it is malformed).
//
// Thread safety: a value type; Random() may be called from any thread.
#pragma once

#include <compare>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace budvln {

struct RunId {
  uint64_t hi = 0, lo = 0;

  // A fresh id from the operating system's entropy (std::random_device);
  // never all-zero.
  static RunId Random();
  // The id of 32 hex digits (either case); nullopt for anything else or
  // for the all-zero id.
  static std::optional<RunId> Parse(std::string_view hex);

  bool valid() const { return hi != 0 || lo != 0; }
  // 32 lower-case hex digits, hi first.
  std::string Hex() const;
  // The first 8 hex digits, for log lines (like a short git hash).
  std::string Short() const { return Hex().substr(0, 8); }

  // NOLINTNEXTLINE(modernize-use-nullptr): clang-tidy reads the defaulted <=>'s literal 0
  friend auto operator<=>(const RunId&, const RunId&) = default;
};

}  // namespace budvln
