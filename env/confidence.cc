#include "env/confidence.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "core/error.h"
#include "core/rng.h"
#include "env/json_fields.h"

namespace budvln::env {

namespace {

// The episodes of a sample grouped by path: per path the sum of its values
// and its episode count, in order of first appearance.
struct Clusters {
  std::vector<double> sums;
  std::vector<int64_t> counts;
};

Clusters Group(const std::vector<double>& values, const std::vector<int64_t>& paths) {
  std::map<int64_t, size_t> index;
  Clusters c;
  for (size_t i = 0; i < values.size(); ++i) {
    const auto [it, added] = index.try_emplace(paths[i], c.sums.size());
    if (added) {
      c.sums.push_back(0);
      c.counts.push_back(0);
    }
    c.sums[it->second] += values[i];
    c.counts[it->second] += 1;
  }
  return c;
}

// The q-quantile of sorted `v` (linear between order statistics).
double Quantile(const std::vector<double>& v, double q) {
  const double at = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// The B resampled means of the clusters, sorted.
std::vector<double> Resample(const Clusters& c, const BootstrapOptions& o) {
  BUDVLN_CHECK(o.resamples >= 1 && o.level > 0 && o.level < 1);
  Rng rng = Rng::Stream(o.seed, "cluster bootstrap");
  const uint64_t n = c.sums.size();
  std::vector<double> means(static_cast<size_t>(o.resamples));
  for (double& m : means) {
    double sum = 0;
    int64_t count = 0;
    for (uint64_t k = 0; k < n; ++k) {
      const size_t p = static_cast<size_t>(rng.UniformInt(n));
      sum += c.sums[p];
      count += c.counts[p];
    }
    m = sum / static_cast<double>(count);
  }
  std::sort(means.begin(), means.end());
  return means;
}

int64_t CountPaths(const std::vector<int64_t>& paths) {
  return static_cast<int64_t>(std::set<int64_t>(paths.begin(), paths.end()).size());
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// The interval of `values` and, when the mean is finite, the sorted
// resampled means it was taken from (else empty).
Interval Bootstrap(const std::vector<double>& values, const std::vector<int64_t>& paths,
                   const BootstrapOptions& options, std::vector<double>* means) {
  if (values.size() != paths.size()) {
    Fail("bootstrap: {} values but {} paths", values.size(), paths.size());
  }
  if (values.empty()) Fail("bootstrap: no episodes");
  Interval r;
  r.mean = Mean(values);
  means->clear();
  if (!std::isfinite(r.mean)) {
    r.low = r.high = r.mean;
    return r;
  }
  *means = Resample(Group(values, paths), options);
  r.low = Quantile(*means, (1 - options.level) / 2);
  r.high = Quantile(*means, (1 + options.level) / 2);
  return r;
}

}  // namespace

Interval ClusterBootstrap(const std::vector<double>& values, const std::vector<int64_t>& paths,
                          const BootstrapOptions& options) {
  std::vector<double> means;
  return Bootstrap(values, paths, options, &means);
}

Summary Summarize(const std::vector<EvaluatedEpisode>& episodes, const BootstrapOptions& options) {
  if (episodes.empty()) Fail("bootstrap: no episodes");
  Summary s;
  std::vector<int64_t> paths;
  for (const auto& e : episodes) paths.push_back(e.path_id);
  s.episodes = static_cast<int64_t>(episodes.size());
  s.paths = CountPaths(paths);
  for (int m = 0; m < kNumReportedMetrics; ++m) {
    std::vector<double> values;
    for (const auto& e : episodes) values.push_back(e.metrics.*kReportedMetrics[m].member);
    s.metrics[m] = ClusterBootstrap(values, paths, options);
  }
  return s;
}

Comparison ComparePaired(const std::vector<EvaluatedEpisode>& a,
                         const std::vector<EvaluatedEpisode>& b, const BootstrapOptions& options) {
  std::map<int64_t, const EvaluatedEpisode*> in_b;
  for (const auto& e : b) in_b[e.episode_id] = &e;
  std::vector<std::pair<const EvaluatedEpisode*, const EvaluatedEpisode*>> pairs;
  for (const auto& e : a) {
    const auto it = in_b.find(e.episode_id);
    if (it == in_b.end()) continue;
    if (it->second->path_id != e.path_id) {
      Fail("compare: episode {} is on path {} in one evaluation and {} in the other", e.episode_id,
           e.path_id, it->second->path_id);
    }
    pairs.emplace_back(&e, it->second);
  }
  if (pairs.empty()) Fail("compare: the two evaluations share no episode");
  Comparison c;
  std::vector<int64_t> paths;
  for (const auto& [ea, eb] : pairs) paths.push_back(ea->path_id);
  c.episodes = static_cast<int64_t>(pairs.size());
  c.paths = CountPaths(paths);
  for (int m = 0; m < kNumReportedMetrics; ++m) {
    const auto member = kReportedMetrics[m].member;
    std::vector<double> diff;
    for (const auto& [ea, eb] : pairs) {
      const double va = ea->metrics.*member, vb = eb->metrics.*member;
      // Two unreachable goals (NE infinite in both) differ by nothing.
      diff.push_back(va == vb ? 0.0 : vb - va);
    }
    PairedDifference& d = c.metrics[m];
    std::vector<double> means;
    d.difference = Bootstrap(diff, paths, options, &means);
    if (means.empty()) {  // an infinite difference: one side reached the goal's island only
      d.p_value = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const auto below = std::upper_bound(means.begin(), means.end(), 0.0) - means.begin();
    const auto above = means.end() - std::lower_bound(means.begin(), means.end(), 0.0);
    const double n = static_cast<double>(means.size());
    d.p_value = std::min(1.0, 2 * std::min(below / n, above / n));
  }
  return c;
}

std::vector<EvaluatedEpisode> ReadEvaluation(const std::string& path) {
  namespace jf = json_fields;
  std::ifstream in(path);
  if (!in) Fail("{}: cannot open the evaluation file", path);
  std::vector<EvaluatedEpisode> out;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty()) continue;
    const jf::Json j = jf::Parse(line, path);
    const jf::Where w{path, "line " + std::to_string(line_no)};
    EvaluatedEpisode e;
    e.episode_id = jf::Int(j, "episode_id", w);
    if (!j.is_object() || !j.contains("trajectory_id")) {
      jf::FailAt(w, "trajectory_id",
                 "missing (the file predates path-clustered intervals: evaluate the checkpoint "
                 "again)");
    }
    e.path_id = jf::Int(j, "trajectory_id", w);
    EpisodeMetrics& m = e.metrics;
    // An unreachable goal's NE is infinite, which JSON writes as null.
    const jf::Json& ne = jf::Field(j, "ne", w);
    m.distance_to_goal =
        ne.is_null() ? std::numeric_limits<double>::infinity() : jf::Number(j, "ne", w);
    m.oracle_success = jf::Number(j, "oracle_success", w);
    m.success = jf::Number(j, "success", w);
    m.spl = jf::Number(j, "spl", w);
    m.ndtw = jf::Number(j, "ndtw", w);
    m.sdtw = jf::Number(j, "sdtw", w);
    m.path_length = jf::Number(j, "path_length", w);
    out.push_back(e);
  }
  if (out.empty()) Fail("{}: no episodes", path);
  return out;
}

}  // namespace budvln::env
