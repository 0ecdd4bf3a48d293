// `budvln compare A B [A B ...]`: evaluations of the same episodes
// (per-episode files eval_<tag>_<split>.jsonl, from `budvln eval` or a
// training run), each side with its 95% intervals, and the paired difference
// B - A per metric with its interval and p-value (env/confidence.h: a
// bootstrap over reference paths, episodes matched by id).
//
// With several pairs (one per seed and split, say) the sides and the
// difference are pooled: the statistic is the mean over every matched
// episode of every pair, and a resampled reference path brings its episodes
// of every pair of its stratum (`--strata`, one label per pair, usually the
// split; by default all pairs share one). `--json` prints the same numbers as
// one JSON object for scripts (scripts/results.py).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/cli.h"
#include "apps/eval_report.h"
#include "core/error.h"

namespace budvln::apps {

namespace {

struct CompareArgs {
  std::vector<std::string> files;  // A B [A B ...]
  std::string strata;              // comma-separated, one label per pair
  int resamples = 2000;
  uint64_t seed = 1;
  bool json = false;
};

std::string Stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

// A non-finite value (NE with an unreachable goal) as JSON null.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json SummaryJson(const env::Summary& s) {
  nlohmann::json metrics;
  for (int m = 0; m < env::kNumReportedMetrics; ++m) {
    const env::Interval& v = s.metrics[m];
    metrics[env::kReportedMetrics[m].name] = {
        {"mean", Number(v.mean)}, {"low", Number(v.low)}, {"high", Number(v.high)}};
  }
  return {{"episodes", s.episodes}, {"paths", s.paths}, {"metrics", metrics}};
}

nlohmann::json ComparisonJson(const env::Comparison& c) {
  nlohmann::json metrics;
  for (int m = 0; m < env::kNumReportedMetrics; ++m) {
    const env::PairedDifference& d = c.metrics[m];
    metrics[env::kReportedMetrics[m].name] = {{"mean", Number(d.difference.mean)},
                                              {"low", Number(d.difference.low)},
                                              {"high", Number(d.difference.high)},
                                              {"p", Number(d.p_value)}};
  }
  return {{"episodes", c.episodes}, {"paths", c.paths}, {"metrics", metrics}};
}

void RunCompare(const CompareArgs& args) {
  if (args.files.size() % 2 != 0) {
    Fail("compare: {} files given; they come in pairs A B (one pair per seed or split)",
         args.files.size());
  }
  const size_t n = args.files.size() / 2;
  std::vector<std::string> strata;
  for (size_t at = 0; !args.strata.empty() && at <= args.strata.size();) {
    const size_t comma = std::min(args.strata.find(',', at), args.strata.size());
    strata.push_back(args.strata.substr(at, comma - at));
    at = comma + 1;
  }
  if (!strata.empty() && strata.size() != n) {
    Fail("compare: --strata has {} labels for {} pairs (give one per pair, or none)", strata.size(),
         n);
  }
  env::BootstrapOptions o;
  o.resamples = args.resamples;
  o.seed = args.seed;
  std::vector<env::EvaluationPair> pairs(n);
  for (size_t i = 0; i < n; ++i) {
    pairs[i].stratum = strata.empty() ? "" : strata[i];
    pairs[i].a = env::ReadEvaluation(args.files[2 * i]);
    pairs[i].b = env::ReadEvaluation(args.files[2 * i + 1]);
  }
  const env::Summary a = env::Summarize(env::PooledSide(pairs, false), o);
  const env::Summary b = env::Summarize(env::PooledSide(pairs, true), o);
  const env::Comparison c = env::ComparePooled(pairs, o);
  if (args.json) {
    const nlohmann::json out = {{"pairs", n},
                                {"resamples", o.resamples},
                                {"a", SummaryJson(a)},
                                {"b", SummaryJson(b)},
                                {"difference", ComparisonJson(c)}};
    std::puts(out.dump().c_str());
    return;
  }
  const std::string a_name = n == 1 ? Stem(args.files[0]) : fmt::format("{} files", n);
  const std::string b_name = n == 1 ? Stem(args.files[1]) : fmt::format("{} files", n);
  std::fputs(FormatTable({{"A", a_name, a}, {"B", b_name, b}}).c_str(), stdout);
  const std::string what = n == 1 ? "shared episodes" : fmt::format("{} pairs pooled", n);
  std::fputs(("\n" + FormatComparison("A", "B", what, c)).c_str(), stdout);
}

}  // namespace

void RegisterCompareCommand(CLI::App* app) {
  static CompareArgs args;
  auto* cmd = app->add_subcommand(
      "compare",
      "Evaluations of the same episodes (eval_*.jsonl, in pairs A B): intervals and the paired "
      "difference B - A, pooled over the pairs");
  cmd->add_option("files", args.files,
                  "Per-episode evaluation files A B [A B ...], one pair per seed or split")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--strata", args.strata,
                  "Comma-separated, one label per pair (e.g. its split): a reference path is a "
                  "(label, trajectory_id); default: one label for all");
  cmd->add_option("--resamples", args.resamples, "Bootstrap resamples")
      ->check(CLI::Range(100, 1000000));
  cmd->add_option("--seed", args.seed, "Bootstrap seed");
  cmd->add_flag("--json", args.json, "Print the numbers as one JSON object");
  cmd->callback([] { RunCompare(args); });
}

}  // namespace budvln::apps
