// Logging: spdlog behind two calls, so the rest of the code uses the macros of
// spdlog (SPDLOG_INFO, ...) or spdlog::info and never configures sinks itself.
//
// Thread safety: InitLogging and AddLogFile are for start-up (one thread);
// logging itself is thread-safe (spdlog's multi-threaded sinks).
#pragma once

#include <spdlog/spdlog.h>

#include <string>

namespace budvln {

// Logs to stderr at `level` ("trace", "debug", "info", "warn", "error", "off").
// Throws Error on an unknown level name.
void InitLogging(const std::string& level);

// Also writes every message (at debug and above) to `path`, appending.
// Throws Error if the file cannot be opened.
void AddLogFile(const std::string& path);

}  // namespace budvln
