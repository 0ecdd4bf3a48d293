// How the `budvln` commands print evaluations: each metric with its 95%
// interval (bootstrapped over reference paths, env/confidence.h), and paired
// differences of two evaluations of the same episodes.
//
// Thread safety: pure functions.
#pragma once

#include <string>
#include <vector>

#include "env/confidence.h"

namespace budvln::apps {

// One row of an evaluation table: a policy's evaluation of a split, read
// from its per-episode file.
struct EvalRow {
  std::string policy, split;
  env::Summary summary;
};

// The table: NE and TL in metres, OS, SR, SPL and nDTW in percent, each as
// "mean [low, high]", then the episodes and paths.
std::string FormatTable(const std::vector<EvalRow>& rows);

// "<b_name> - <a_name>, <split> (paired, N episodes on P paths):" and one
// line per metric: the mean difference, its interval and its p-value.
std::string FormatComparison(const std::string& a_name, const std::string& b_name,
                             const std::string& split, const env::Comparison& c);

}  // namespace budvln::apps
