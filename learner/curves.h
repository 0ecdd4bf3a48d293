// Training curves as a PNG (OpenCV): one small line chart per metric, read
// from a run's metrics.jsonl (one JSON object per line).
//
// Thread safety: pure functions.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace budvln::learner {

struct CurveSpec {
  std::string y;      // key of the plotted value, e.g. "loss.grpo" (dots walk nested objects)
  std::string title;  // chart title; the key when empty
};

// Plots every spec against the key `x` (e.g. "update" or "wall_seconds").
// Lines that lack `x` or a spec's key are skipped for that chart; a chart with
// no points says so. Throws Error if the metrics file cannot be read or the
// PNG cannot be written; a malformed line is an Error naming the line.
void WriteCurvesPng(const std::filesystem::path& metrics_jsonl, const std::string& x,
                    const std::vector<CurveSpec>& specs, const std::filesystem::path& png);

// The points (x, y) that WriteCurvesPng would plot for one key.
std::vector<std::pair<double, double>> ReadSeries(const std::filesystem::path& metrics_jsonl,
                                                  const std::string& x, const std::string& y);

}  // namespace budvln::learner
