// Statistics of a dataset's splits (path length, ground-truth steps,
// instruction length, vocabulary use), compared with the R2R-CE figures of
// docs/reference.md "Dataset files", as text and as one PNG of histograms.
//
// Thread safety: pure functions of their arguments.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/records.h"

namespace budvln::env::gen {

// R2R-CE reference figures (docs/reference.md "Dataset files").
inline constexpr double kR2rMeanPathM = 10.0;
inline constexpr double kR2rMeanSteps = 56.0;
inline constexpr double kR2rMeanWords = 29.0;
struct R2rSplitSize {
  const char* split;
  int64_t episodes;
  int64_t scenes;  // -1 when docs/reference.md does not give it
};
inline constexpr R2rSplitSize kR2rSplitSizes[] = {
    {"train", 10819, 61}, {"val_seen", 778, 53}, {"val_unseen", 1839, 11}, {"test", 3408, -1}};

struct Histogram {
  double lo = 0, width = 1;
  std::vector<int64_t> counts;
};

struct SplitStats {
  std::string split;
  int64_t episodes = 0, trajectories = 0, scenes = 0;
  double mean_path_m = 0, min_path_m = 0, max_path_m = 0;
  double mean_steps = 0, mean_words = 0, min_words = 0, max_words = 0;
  int64_t distinct_words = 0;  // word types used by the split's instructions
  Histogram path_m, steps, words;
  std::vector<std::pair<std::string, int64_t>> top_words;  // most frequent first
};

// Statistics of one split's episodes (gt_actions may be empty: steps 0).
SplitStats ComputeSplitStats(const std::string& split, const std::vector<Episode>& episodes);

// A printable table of the splits beside the R2R-CE figures.
std::string FormatStats(const std::vector<SplitStats>& splits);

// Draws the histograms of every split (one row per split) with the R2R-CE
// means marked, into a PNG. Throws Error naming `path` when it cannot be
// written.
void WriteStatsPng(const std::vector<SplitStats>& splits, const std::string& path);

}  // namespace budvln::env::gen
