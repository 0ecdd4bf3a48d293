// The helpers the parts of TrainingSession share (session_internal.h).
#include "learner/session_internal.h"

#include <time.h>

#include <chrono>

namespace budvln::learner::session_internal {

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::array<uint64_t, kNumVerdicts> InboxCounts(const RolloutInbox& inbox) {
  std::array<uint64_t, kNumVerdicts> c{};
  for (int v = 0; v < kNumVerdicts; ++v) c[v] = inbox.count(static_cast<Verdict>(v));
  return c;
}

nlohmann::json InboxDelta(const std::array<uint64_t, kNumVerdicts>& before,
                          const RolloutInbox& inbox) {
  nlohmann::json j = nlohmann::json::object();
  for (int v = 0; v < kNumVerdicts; ++v) {
    j[VerdictName(static_cast<Verdict>(v))] = inbox.count(static_cast<Verdict>(v)) - before[v];
  }
  return j;
}

}  // namespace budvln::learner::session_internal
