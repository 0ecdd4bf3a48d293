// Internal to learner/session*.cc: what the parts of TrainingSession share
// (clocks, the progress line, the inbox's counts per round).
//
// Thread safety: one thread (the session's).
#pragma once

#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "learner/rollout_inbox.h"

namespace budvln::learner::session_internal {

// Seconds on the steady clock.
double NowSeconds();

// CPU time of this process, every thread.
double ProcessCpuSeconds();

// The live progress line: rewritten in place on a terminal; on a pipe or a
// file only the reports marked `keep` are written, one per line.
class ProgressLine {
 public:
  ProgressLine() : tty_(isatty(fileno(stderr)) != 0) {}
  ~ProgressLine() { End(); }
  void Show(const std::string& text, bool keep) {
    if (tty_) {
      std::fprintf(stderr, "\r%s\x1b[K", text.c_str());
      open_ = true;
    } else if (keep) {
      std::fprintf(stderr, "%s\n", text.c_str());
    }
  }
  void End() {
    if (open_) std::fprintf(stderr, "\n");
    open_ = false;
  }

 private:
  bool tty_;
  bool open_ = false;
};

// The inbox's verdict counts now, and what it decided about the rollouts
// that arrived since `before` (accepted, unknown_task, duplicate, stale,
// malformed).
std::array<uint64_t, kNumVerdicts> InboxCounts(const RolloutInbox& inbox);
nlohmann::json InboxDelta(const std::array<uint64_t, kNumVerdicts>& before,
                          const RolloutInbox& inbox);

}  // namespace budvln::learner::session_internal
