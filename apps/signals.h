// Ctrl-C and SIGTERM for long-running commands: the first signal asks the
// command to stop cleanly (it finishes or checkpoints what it is doing, tells
// its peers, closes its transport); a second one ends the process at once.
//
// Thread safety: StopRequested() may be read from any thread; install once,
// from the main thread, before starting other threads.
#pragma once

#include <atomic>

namespace budvln::apps {

// Installs the handlers for SIGINT and SIGTERM and returns the flag they set.
const std::atomic<bool>& InstallStopSignals();

}  // namespace budvln::apps
