// How sure an evaluation is: confidence intervals of its metrics by a
// bootstrap over reference paths, and the paired comparison of two
// evaluations of the same episodes.
//
// R2R-style datasets give each reference path several instructions (three in
// R2R), and the episodes of one path succeed or fail together far more often
// than independent episodes would, so the path, not the episode, is the unit
// that is resampled (a cluster bootstrap):
//
//   episodes (value, path) -> per path: sum of values, episode count
//   B times: draw as many paths as there are, with replacement;
//            statistic = (sum of the drawn paths' sums) / (their episodes)
//   interval = the (1 - level)/2 and (1 + level)/2 quantiles of the B
//              statistics (percentile bootstrap), around the plain mean
//
// A paired comparison does the same on the per-episode differences b - a of
// two evaluations matched by episode id; its two-sided p-value is twice the
// smaller share of resampled mean differences on either side of zero (at
// most 1). Identical evaluations give a difference of exactly 0, the
// interval [0, 0] and p = 1.
//
// A pooled comparison joins several such pairs (one per seed and split, say)
// into one sample: its statistic is the mean difference over every matched
// episode of every pair, and its clusters are reference paths identified by
// (stratum, trajectory_id), the stratum being a label the caller gives each
// pair (its split). A drawn path brings its episodes of every pair of its
// stratum: the same path evaluated under three seeds is one cluster of
// their episodes, and two splits that reuse a trajectory id stay apart.
//
// Everything is seeded (BootstrapOptions::seed): the same inputs give the
// same intervals.
//
// Thread safety: pure functions of their arguments.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/records.h"
#include "env/metrics.h"

namespace budvln::env {

struct BootstrapOptions {
  int resamples = 2000;  // B
  double level = 0.95;   // coverage of the interval
  uint64_t seed = 1;
};

struct Interval {
  double mean = 0;  // the plain mean over episodes
  double low = 0, high = 0;
};

// The metrics a report gives intervals for, in table order: the name used
// in files ("ne", "os", "sr", "spl", "ndtw", "sdtw", "tl"), the label tables
// print, whether it is a rate (printed in percent), and the member holding
// it in an episode's metrics and in their means.
struct ReportedMetric {
  const char* name;
  const char* label;
  bool percent;
  double EpisodeMetrics::*member;
  double MeanMetrics::*mean;
};
inline constexpr ReportedMetric kReportedMetrics[] = {
    {"ne", "NE", false, &EpisodeMetrics::distance_to_goal, &MeanMetrics::distance_to_goal},
    {"os", "OS", true, &EpisodeMetrics::oracle_success, &MeanMetrics::oracle_success},
    {"sr", "SR", true, &EpisodeMetrics::success, &MeanMetrics::success},
    {"spl", "SPL", true, &EpisodeMetrics::spl, &MeanMetrics::spl},
    {"ndtw", "nDTW", true, &EpisodeMetrics::ndtw, &MeanMetrics::ndtw},
    {"sdtw", "SDTW", true, &EpisodeMetrics::sdtw, &MeanMetrics::sdtw},
    {"tl", "TL", false, &EpisodeMetrics::path_length, &MeanMetrics::path_length}};
inline constexpr int kNumReportedMetrics = sizeof(kReportedMetrics) / sizeof(kReportedMetrics[0]);

// One evaluated episode: its id, its reference path (trajectory_id) and its
// metrics.
struct EvaluatedEpisode {
  int64_t episode_id = 0;
  int64_t path_id = 0;
  EpisodeMetrics metrics;
};

// The cluster-bootstrap interval of the mean of `values`, `paths[i]` being
// the path of values[i]. Throws Error when the sizes differ or the sample is
// empty. A value that is not finite (an unreachable goal's NE) makes the
// interval [mean, mean] of that non-finite mean.
Interval ClusterBootstrap(const std::vector<double>& values, const std::vector<int64_t>& paths,
                          const BootstrapOptions& options);

struct Summary {
  int64_t episodes = 0, paths = 0;
  Interval metrics[kNumReportedMetrics];  // as kReportedMetrics
};
// Every reported metric of an evaluation with its interval. Throws Error
// when `episodes` is empty.
Summary Summarize(const std::vector<EvaluatedEpisode>& episodes, const BootstrapOptions& options);

struct PairedDifference {
  Interval difference;  // of b - a
  double p_value = 1;
};
struct Comparison {
  int64_t episodes = 0, paths = 0;  // those both evaluations hold
  PairedDifference metrics[kNumReportedMetrics];
};
// b - a over the episodes both hold (matched by id; the path is a's): the
// pooled comparison of the one pair {a, b}. Throws Error when they share no
// episode or an episode's path differs between them.
Comparison ComparePaired(const std::vector<EvaluatedEpisode>& a,
                         const std::vector<EvaluatedEpisode>& b, const BootstrapOptions& options);

// One pair of evaluations of the same episodes and the stratum of its paths
// (see the top of this file).
struct EvaluationPair {
  std::string stratum;
  std::vector<EvaluatedEpisode> a, b;
};

// b - a pooled over `pairs`, episodes matched by id within each pair.
// Throws Error when there is no pair, a pair shares no episode or an
// episode's path differs between its two evaluations (naming the pair by
// its index and stratum).
Comparison ComparePooled(const std::vector<EvaluationPair>& pairs, const BootstrapOptions& options);

// One side (a, or b when `side_b`) of `pairs` as one sample for Summarize:
// every episode of every pair, its path_id replaced by the id of its
// (stratum, trajectory_id) cluster: the clusters ComparePooled resamples.
std::vector<EvaluatedEpisode> PooledSide(const std::vector<EvaluationPair>& pairs, bool side_b);

// Reads an evaluation's per-episode file (eval_<tag>_<split>.jsonl: one JSON
// object per line with episode_id, trajectory_id, ne, oracle_success,
// success, spl, ndtw, sdtw, path_length). Throws Error naming the file, line
// and key when it cannot be read.
std::vector<EvaluatedEpisode> ReadEvaluation(const std::string& path);

}  // namespace budvln::env
