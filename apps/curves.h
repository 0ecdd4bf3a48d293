// A run's training curves (<run>/curves.png), drawn by scripts/plot_run.py
// with matplotlib (Debian's /usr/bin/python3, python3-matplotlib): one column
// per phase, x in updates and env steps, raw and smoothed series, the
// evaluations with their intervals (docs/metrics.md says what is plotted).
//
// Thread safety: reentrant (one child process per call).
#pragma once

#include <filesystem>
#include <string>

namespace budvln::apps {

// Runs scripts/plot_run.py of this source tree on `run_dir`. Returns "" on
// success, else why curves.png was not written (the script or python is
// missing, or it failed: its last line), for a warning; never throws.
std::string WriteCurvesPng(const std::filesystem::path& run_dir);

}  // namespace budvln::apps
