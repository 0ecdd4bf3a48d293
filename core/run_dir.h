// A run directory: runs/<name>/ holding the effective config.yaml, the run's
// identity (run_id: 32 hex digits, core/run_id.h), the log file (log.txt) and
// metrics.jsonl, plus whatever the run writes (checkpoints, evaluation
// results, plots).
//
// Identity: creating a directory (kCreate, or kOverwrite, which empties it
// first) makes a new random run id; kResume reuses the stored one, so a
// resumed learner is recognised by its actors as the same run. (A directory
// made before run ids existed gets one on its first resume.)
//
// An existing run directory is never overwritten unless the caller asks:
// kCreate fails if it exists, kOverwrite empties it first, kResume reuses it
// (and requires it to exist). A run_id file that is not 32 hex digits is an
// Error naming it.
//
// Thread safety: RunDir is not thread-safe except AppendMetrics, which may be
// called from any thread.
#pragma once

#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>

#include "core/config.h"
#include "core/run_id.h"

namespace budvln {

struct RunConfig {
  std::string name = "quickstart";
  std::string root = "runs";
  uint64_t seed = 1;
  int threads = 2;
  std::string log_level = "info";
};
const config::Section<RunConfig>& RunConfigSection();

class RunDir {
 public:
  enum class Mode { kCreate, kOverwrite, kResume };

  // Creates or opens <root>/<name>, writes config.yaml (except on resume,
  // where the stored config must match `config`), adds the log file to the
  // logger. Throws Error when the directory exists under kCreate, is missing
  // under kResume, or cannot be written.
  static RunDir Open(const std::string& root, const std::string& name, Mode mode,
                     const config::Config& config);

  const std::filesystem::path& path() const { return path_; }
  // The run's identity (never all-zero).
  const RunId& run_id() const { return run_id_; }
  std::filesystem::path File(const std::string& name) const { return path_ / name; }

  // Appends one JSON object (one line) to metrics.jsonl and flushes it.
  void AppendMetrics(const std::string& json_line);
  // Lines metrics.jsonl holds (those found on opening plus those appended).
  size_t metrics_lines() const;
  // Keeps the first `lines` lines of metrics.jsonl and drops the rest: a
  // resumed run rewinds to its checkpoint, then appends what it redoes.
  // Throws Error if the file holds fewer lines.
  void RewindMetrics(size_t lines);

  RunDir(RunDir&&) noexcept;
  RunDir& operator=(RunDir&&) noexcept;
  ~RunDir();

 private:
  explicit RunDir(std::filesystem::path path);
  std::filesystem::path path_;
  RunId run_id_;
  std::unique_ptr<std::mutex> metrics_mu_;
  std::ofstream metrics_;     // guarded by *metrics_mu_
  size_t metrics_lines_ = 0;  // guarded by *metrics_mu_
};

// Writes `contents` to `path` atomically (a temporary file of this process
// and call, then a rename), so a reader or a crash never sees a half-written
// file, and processes writing the same file at once each leave a whole one.
// Throws Error on failure.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents);

// Reads a whole file. Throws Error naming the file on failure.
std::string ReadFile(const std::filesystem::path& path);

}  // namespace budvln
