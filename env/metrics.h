// VLN-CE metrics (docs/reference.md "Metrics") and their aggregation.
//
// An EpisodeTracker accumulates what the metrics need while an episode runs
// (the Env owns one); EpisodeMetrics are then computed exactly as habitat-lab
// / VLN-CE define them, except that nDTW uses exact DTW (the reference uses
// the fastdtw approximation). MetricsTable keeps per-episode records and
// their plain means.
//
// Thread safety: values; use one per thread or guard them.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "core/records.h"

namespace budvln::env {

// Exact dynamic-time-warping distance between two point sequences with 3-D
// Euclidean point costs; +infinity if either is empty.
double DtwDistance(const std::vector<Vec3d>& p, const std::vector<Vec3d>& r);
// nDTW = exp(-DTW(P, R) / (|R| * threshold)); 0 if either is empty.
double Ndtw(const std::vector<Vec3d>& p, const std::vector<Vec3d>& r, double threshold);

// SPL = success * l_star / max(l_star, path_length), 1 * success when both are 0.
double Spl(bool success, double l_star, double path_length);

struct MetricRules {
  double success_distance_m = 3.0;  // strict: distance < this
  double ndtw_threshold_m = 3.0;
};

// What the metrics need from one episode, updated after every action.
struct EpisodeTracker {
  double l_star = 0;  // geodesic start-to-goal at reset
  double distance_to_goal = std::numeric_limits<double>::infinity();
  double min_distance_to_goal = std::numeric_limits<double>::infinity();
  bool oracle_success = false;  // sticky
  bool called_stop = false;
  double path_length = 0;
  int32_t steps_taken = 0;
  // Agent positions with consecutive repeats removed, the start included.
  std::vector<Vec3d> positions;

  // Starts an episode at `start` with distance `d` to the goal (= L*).
  void Reset(const Vec3d& start, double d, const MetricRules& rules);
  // Records one action: where it ended, the distance to the goal there, and
  // whether it was STOP.
  void Record(const Vec3d& position, double d, bool stop, const MetricRules& rules);
  // The metrics so far, against the ground-truth locations `gt`.
  EpisodeMetrics Compute(const std::vector<Vec3d>& gt, const MetricRules& rules) const;
};

// Plain means over episodes.
struct MeanMetrics {
  int64_t episodes = 0;
  double distance_to_goal = 0, success = 0, oracle_success = 0, oracle_navigation_error = 0;
  double path_length = 0, spl = 0, ndtw = 0, sdtw = 0, steps_taken = 0;
};

// Its field list (core/records.h): the names are the keys of the means in
// metrics lines and run states; after `episodes`, member k is the mean of
// member k of EpisodeMetrics' list (MetricsTable::Mean relies on it).
template <typename F, typename... R>
requires(sizeof...(R) > 0 &&
         (RecordOf<R, MeanMetrics> && ...)) constexpr void ForEachField(F&& f, R&... r) {
  f(Field{"episodes"}, r.episodes...);
  f(Field{"ne"}, r.distance_to_goal...);
  f(Field{"sr"}, r.success...);
  f(Field{"os"}, r.oracle_success...);
  f(Field{"oracle_ne"}, r.oracle_navigation_error...);
  f(Field{"path_length"}, r.path_length...);
  f(Field{"spl"}, r.spl...);
  f(Field{"ndtw"}, r.ndtw...);
  f(Field{"sdtw"}, r.sdtw...);
  f(Field{"steps"}, r.steps_taken...);
}

class MetricsTable {
 public:
  struct Row {
    int64_t episode_id = 0;
    EpisodeMetrics metrics;
  };
  void Add(int64_t episode_id, const EpisodeMetrics& m) { rows_.push_back({episode_id, m}); }
  const std::vector<Row>& rows() const { return rows_; }
  MeanMetrics Mean() const;

 private:
  std::vector<Row> rows_;
};

}  // namespace budvln::env
