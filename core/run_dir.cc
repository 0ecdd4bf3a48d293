#include "core/run_dir.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <sstream>
#include <system_error>

#include "core/error.h"
#include "core/log.h"

namespace budvln {
namespace {

// errno's text; std::strerror may share one buffer between threads.
std::string ErrnoMessage() { return std::generic_category().message(errno); }

}  // namespace

namespace fs = std::filesystem;

const config::Section<RunConfig>& RunConfigSection() {
  static const auto* section =
      &(new config::Section<RunConfig>("run"))
           ->Key("name", &RunConfig::name, "Name of the run: its directory is <root>/<name>")
           .Key("root", &RunConfig::root, "Directory that holds run directories")
           .Key("seed", &RunConfig::seed, "Master seed; every random stream derives from it",
                {.min = 0})
           .Key("threads", &RunConfig::threads,
                "CPU threads the whole process may use (learner and actors together)",
                {.min = 1, .max = 256})
           .Key("log_level", &RunConfig::log_level, "Terminal log level",
                {.choices = {"trace", "debug", "info", "warn", "error", "off"}});
  return *section;
}

void WriteFileAtomic(const fs::path& path, const std::string& contents) {
  // A temporary name of this process and call, so that processes (or
  // threads) writing the same file at once never write into each other's.
  static std::atomic<uint64_t> calls{0};
  const fs::path tmp = fmt::format("{}.{}-{}.tmp", path.string(), ::getpid(), calls.fetch_add(1));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) Fail("cannot write '{}': {}", tmp.string(), ErrnoMessage());
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) Fail("cannot write '{}': {}", tmp.string(), ErrnoMessage());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    Fail("cannot rename '{}' to '{}': {}", tmp.string(), path.string(), ec.message());
  }
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail("cannot open '{}': {}", path.string(), ErrnoMessage());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RunDir::RunDir(fs::path path) : path_(std::move(path)), metrics_mu_(new std::mutex) {}
RunDir::RunDir(RunDir&&) noexcept = default;
RunDir& RunDir::operator=(RunDir&&) noexcept = default;
RunDir::~RunDir() = default;

RunDir RunDir::Open(const std::string& root, const std::string& name, Mode mode,
                    const config::Config& config) {
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
    Fail("run.name '{}' must be a plain directory name", name);
  }
  const fs::path path = fs::path(root) / name;
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  switch (mode) {
    case Mode::kCreate:
      if (exists) {
        Fail(
            "run directory '{}' already exists (choose another run.name, or pass --overwrite "
            "or --resume)",
            path.string());
      }
      break;
    case Mode::kOverwrite:
      if (exists) fs::remove_all(path, ec);
      if (ec) Fail("cannot remove '{}': {}", path.string(), ec.message());
      break;
    case Mode::kResume:
      if (!exists) Fail("cannot resume: run directory '{}' does not exist", path.string());
      break;
  }
  fs::create_directories(path, ec);
  if (ec) Fail("cannot create run directory '{}': {}", path.string(), ec.message());

  RunDir dir(path);
  const fs::path id_file = path / "run_id";
  if (mode == Mode::kResume && fs::exists(id_file)) {
    std::string text = ReadFile(id_file);
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    const auto id = RunId::Parse(text);
    if (!id) Fail("{}: not a run id (expected 32 hex digits, not all zero)", id_file.string());
    dir.run_id_ = *id;
  } else {
    dir.run_id_ = RunId::Random();
    WriteFileAtomic(id_file, dir.run_id_.Hex() + "\n");
  }
  const std::string yaml = config.ToYaml();
  if (mode == Mode::kResume) {
    // Read through the schema, so a key added since the run began takes its
    // default (what the run did before the key existed) instead of making
    // every older run unresumable; a key since removed is an Error naming it.
    const fs::path stored = path / "config.yaml";
    if (fs::exists(stored) &&
        config::Config::Load(config.schema(), stored.string(), {}).ToYaml() != yaml) {
      Fail(
          "cannot resume '{}': its config.yaml differs from the effective config (compare with "
          "'budvln config show')",
          path.string());
    }
  }
  WriteFileAtomic(path / "config.yaml", yaml);
  AddLogFile((path / "log.txt").string());
  const fs::path metrics = path / "metrics.jsonl";
  if (fs::exists(metrics)) {
    const std::string text = ReadFile(metrics);
    dir.metrics_lines_ = static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
  }
  dir.metrics_.open(metrics, std::ios::app);
  if (!dir.metrics_) Fail("cannot open '{}'", metrics.string());
  return dir;
}

void RunDir::AppendMetrics(const std::string& json_line) {
  std::lock_guard<std::mutex> lock(*metrics_mu_);
  metrics_ << json_line << '\n';
  metrics_.flush();
  ++metrics_lines_;
}

size_t RunDir::metrics_lines() const {
  std::lock_guard<std::mutex> lock(*metrics_mu_);
  return metrics_lines_;
}

void RunDir::RewindMetrics(size_t lines) {
  std::lock_guard<std::mutex> lock(*metrics_mu_);
  const fs::path metrics = path_ / "metrics.jsonl";
  metrics_.flush();
  const std::string text = ReadFile(metrics);
  size_t end = 0;
  for (size_t i = 0; i < lines; ++i) {
    const size_t nl = text.find('\n', end);
    if (nl == std::string::npos) {
      Fail("{}: has {} complete lines, the checkpoint expects {}", metrics.string(), i, lines);
    }
    end = nl + 1;
  }
  metrics_.close();
  WriteFileAtomic(metrics, text.substr(0, end));
  metrics_lines_ = lines;
  metrics_.open(metrics, std::ios::app);
  if (!metrics_) Fail("cannot open '{}'", metrics.string());
}

}  // namespace budvln
