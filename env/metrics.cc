#include "env/metrics.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/error.h"

namespace budvln::env {
namespace {

double Distance(const Vec3d& a, const Vec3d& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

double DtwDistance(const std::vector<Vec3d>& p, const std::vector<Vec3d>& r) {
  if (p.empty() || r.empty()) return std::numeric_limits<double>::infinity();
  // Two rows of the (|p| + 1) x (|r| + 1) cost table.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> prev(r.size() + 1, inf), cur(r.size() + 1, inf);
  prev[0] = 0;
  for (size_t i = 1; i <= p.size(); ++i) {
    cur[0] = inf;
    for (size_t j = 1; j <= r.size(); ++j) {
      const double best = std::min({prev[j], cur[j - 1], prev[j - 1]});
      cur[j] = Distance(p[i - 1], r[j - 1]) + best;
    }
    std::swap(prev, cur);
  }
  return prev[r.size()];
}

double Ndtw(const std::vector<Vec3d>& p, const std::vector<Vec3d>& r, double threshold) {
  if (p.empty() || r.empty()) return 0;
  return std::exp(-DtwDistance(p, r) / (static_cast<double>(r.size()) * threshold));
}

double Spl(bool success, double l_star, double path_length) {
  if (!success) return 0;
  const double denom = std::max(l_star, path_length);
  return denom > 0 ? l_star / denom : 1.0;
}

void EpisodeTracker::Reset(const Vec3d& start, double d, const MetricRules& rules) {
  l_star = d;
  distance_to_goal = d;
  min_distance_to_goal = d;
  oracle_success = d < rules.success_distance_m;
  called_stop = false;
  path_length = 0;
  steps_taken = 0;
  positions.assign(1, start);
}

void EpisodeTracker::Record(const Vec3d& position, double d, bool stop, const MetricRules& rules) {
  ++steps_taken;
  called_stop = called_stop || stop;
  if (position != positions.back()) {
    path_length += Distance(positions.back(), position);
    positions.push_back(position);
  }
  distance_to_goal = d;
  min_distance_to_goal = std::min(min_distance_to_goal, d);
  oracle_success = oracle_success || d < rules.success_distance_m;
}

EpisodeMetrics EpisodeTracker::Compute(const std::vector<Vec3d>& gt,
                                       const MetricRules& rules) const {
  EpisodeMetrics m;
  m.distance_to_goal = distance_to_goal;
  const bool success = called_stop && distance_to_goal < rules.success_distance_m;
  m.success = success ? 1.0 : 0.0;
  m.oracle_success = oracle_success ? 1.0 : 0.0;
  m.oracle_navigation_error = min_distance_to_goal;
  m.path_length = path_length;
  m.spl = Spl(success, l_star, path_length);
  m.ndtw = Ndtw(positions, gt, rules.ndtw_threshold_m);
  m.sdtw = success ? m.ndtw : 0.0;
  m.steps_taken = steps_taken;
  return m;
}

MeanMetrics MetricsTable::Mean() const {
  MeanMetrics mean;
  mean.episodes = static_cast<int64_t>(rows_.size());
  if (rows_.empty()) return mean;
  // Sums in the order of EpisodeMetrics' list, then each divided into the
  // member of the same place in MeanMetrics' (after `episodes`).
  std::vector<double> sums(static_cast<size_t>(ListedFields<EpisodeMetrics>()), 0.0);
  for (const Row& row : rows_) {
    size_t k = 0;
    ForEachField([&](const Field&, const auto& v) { sums[k++] += static_cast<double>(v); },
                 row.metrics);
  }
  const double n = static_cast<double>(rows_.size());
  size_t k = 0;
  ForEachField(
      [&](const Field&, auto& v) {
        if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v)>, double>) v = sums[k++] / n;
      },
      mean);
  BUDVLN_CHECK(k == sums.size());
  return mean;
}

}  // namespace budvln::env
