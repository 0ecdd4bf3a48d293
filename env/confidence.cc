#include "env/confidence.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "core/error.h"
#include "core/rng.h"
#include "env/json_fields.h"
#include "env/record_json.h"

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

// Whether a report uses the EpisodeMetrics member its list calls f.name
// (kReportedMetrics).
bool Reported(const Field& f) {
  static const EpisodeMetrics m{};
  bool reported = false;
  ForEachField(
      [&](const Field& g, const auto& member) {
        if (std::string_view(g.name) != f.name) return;
        for (const ReportedMetric& r : kReportedMetrics) {
          reported = reported || static_cast<const void*>(&member) == &(m.*r.member);
        }
      },
      m);
  return reported;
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
  paths.reserve(episodes.size());
  for (const auto& e : episodes) paths.push_back(e.path_id);
  s.episodes = static_cast<int64_t>(episodes.size());
  s.paths = CountPaths(paths);
  for (int m = 0; m < kNumReportedMetrics; ++m) {
    std::vector<double> values;
    values.reserve(episodes.size());
    for (const auto& e : episodes) values.push_back(e.metrics.*kReportedMetrics[m].member);
    s.metrics[m] = ClusterBootstrap(values, paths, options);
  }
  return s;
}

namespace {

// Dense cluster ids for (stratum, trajectory_id), in order of first use.
class ClusterIds {
 public:
  int64_t Of(const std::string& stratum, int64_t path) {
    return ids_.try_emplace({stratum, path}, static_cast<int64_t>(ids_.size())).first->second;
  }

 private:
  std::map<std::pair<std::string, int64_t>, int64_t> ids_;
};

// " (pair i, stratum s)" when there are several pairs, else nothing: the
// words an error adds to say which pair it is about.
std::string PairName(const std::vector<EvaluationPair>& pairs, size_t i) {
  if (pairs.size() == 1) return "";
  return " (pair " + std::to_string(i + 1) + ", stratum '" + pairs[i].stratum + "')";
}

}  // namespace

Comparison ComparePooled(const std::vector<EvaluationPair>& pairs,
                         const BootstrapOptions& options) {
  if (pairs.empty()) Fail("compare: no pair of evaluations");
  ClusterIds ids;
  std::vector<std::pair<const EvaluatedEpisode*, const EvaluatedEpisode*>> matched;
  std::vector<int64_t> paths;  // the cluster of matched[i]
  for (size_t i = 0; i < pairs.size(); ++i) {
    std::map<int64_t, const EvaluatedEpisode*> in_b;
    for (const auto& e : pairs[i].b) in_b[e.episode_id] = &e;
    const size_t before = matched.size();
    for (const auto& e : pairs[i].a) {
      const auto it = in_b.find(e.episode_id);
      if (it == in_b.end()) continue;
      if (it->second->path_id != e.path_id) {
        Fail("compare: episode {} is on path {} in one evaluation and {} in the other{}",
             e.episode_id, e.path_id, it->second->path_id, PairName(pairs, i));
      }
      matched.emplace_back(&e, it->second);
      paths.push_back(ids.Of(pairs[i].stratum, e.path_id));
    }
    if (matched.size() == before) {
      Fail("compare: the two evaluations share no episode{}", PairName(pairs, i));
    }
  }
  Comparison c;
  c.episodes = static_cast<int64_t>(matched.size());
  c.paths = CountPaths(paths);
  for (int m = 0; m < kNumReportedMetrics; ++m) {
    const auto member = kReportedMetrics[m].member;
    std::vector<double> diff;
    for (const auto& [ea, eb] : matched) {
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

Comparison ComparePaired(const std::vector<EvaluatedEpisode>& a,
                         const std::vector<EvaluatedEpisode>& b, const BootstrapOptions& options) {
  return ComparePooled({{"", a, b}}, options);
}

std::vector<EvaluatedEpisode> PooledSide(const std::vector<EvaluationPair>& pairs, bool side_b) {
  ClusterIds ids;
  std::vector<EvaluatedEpisode> out;
  for (const EvaluationPair& p : pairs) {
    for (EvaluatedEpisode e : side_b ? p.b : p.a) {
      e.path_id = ids.Of(p.stratum, e.path_id);
      out.push_back(e);
    }
  }
  return out;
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
    // The metrics under EpisodeMetrics' list names; those no report uses
    // may be absent (files written before they were), and only NE may be
    // non-finite (null: an unreachable goal).
    const std::string where = path + ": line " + std::to_string(line_no);
    FromJson(j, where, &e.metrics, Members::kAll, [](const Field& f) { return !Reported(f); });
    ForEachField(
        [&](const Field& f, const auto& v) {
          if (Reported(f) && !std::isfinite(static_cast<double>(v)) &&
              static_cast<const void*>(&v) != &e.metrics.distance_to_goal) {
            jf::FailAt(w, f.name, "not a finite number");
          }
        },
        e.metrics);
    out.push_back(e);
  }
  if (out.empty()) Fail("{}: no episodes", path);
  return out;
}

}  // namespace budvln::env
