// Wall-clock time and host identity for what crosses processes and hosts
// (weights' publication time, heartbeats, the learner's announcement).
//
// Thread safety: both functions may be called from any thread.
#pragma once

#include <unistd.h>

#include <chrono>
#include <string>

namespace budvln {

// Seconds since the Unix epoch on the system clock: comparable between
// hosts only as far as their clocks agree (one host: exactly).
inline double UnixSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// This host's name, or "unknown" when it cannot be read.
inline std::string HostName() {
  char buf[256] = {0};
  return gethostname(buf, sizeof(buf) - 1) == 0 ? std::string(buf) : std::string("unknown");
}

}  // namespace budvln
