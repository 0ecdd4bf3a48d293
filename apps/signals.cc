#include "apps/signals.h"

#include <csignal>

namespace budvln::apps {

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "stored from a signal handler");

void OnSignal(int signal) {
  g_stop.store(true);
  std::signal(signal, SIG_DFL);  // a second signal ends the process
}

}  // namespace

const std::atomic<bool>& InstallStopSignals() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  return g_stop;
}

}  // namespace budvln::apps
