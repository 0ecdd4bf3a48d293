#include "core/log.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include "core/error.h"

namespace budvln {

void InitLogging(const std::string& level) {
  const auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") {
    Fail("unknown log level '{}' (use trace, debug, info, warn, error or off)", level);
  }
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  sink->set_level(lvl);
  auto logger = std::make_shared<spdlog::logger>("budvln", sink);
  logger->set_level(std::min(lvl, spdlog::level::debug));
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_default_logger(logger);
}

void AddLogFile(const std::string& path) {
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> sink;
  try {
    sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, /*truncate=*/false);
  } catch (const spdlog::spdlog_ex& e) {
    Fail("cannot open log file '{}': {}", path, e.what());
  }
  sink->set_level(spdlog::level::debug);
  sink->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] [t%t] %v");
  spdlog::default_logger()->sinks().push_back(sink);
}

}  // namespace budvln
