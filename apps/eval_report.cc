#include "apps/eval_report.h"

#include <fmt/format.h>

#include <cmath>
#include <string_view>

namespace budvln::apps {

namespace {

// Percent for the rates, metres for NE and TL.
double Scale(int metric) { return env::kReportedMetrics[metric].percent ? 100.0 : 1.0; }

const char* Label(int metric) { return env::kReportedMetrics[metric].label; }

// The table leaves SDTW out (as VLN-CE's tables do); comparisons keep it.
bool InTable(int metric) { return std::string_view(env::kReportedMetrics[metric].name) != "sdtw"; }

std::string Cell(const env::Interval& v, double scale) {
  if (!std::isfinite(v.mean)) return fmt::format("{:>18}", "inf");
  const int digits = scale == 1.0 ? 2 : 1;
  return fmt::format("{:>6.{}f} [{:.{}f}, {:.{}f}]", scale * v.mean, digits, scale * v.low, digits,
                     scale * v.high, digits);
}

}  // namespace

std::string FormatTable(const std::vector<EvalRow>& rows) {
  std::string s = fmt::format("{:<12} {:<11}", "policy", "split");
  for (int m = 0; m < env::kNumReportedMetrics; ++m) {
    if (InTable(m)) s += fmt::format(" {:>21}", Label(m));
  }
  s += fmt::format(" {:>5} {:>5}\n", "n", "paths");
  for (const EvalRow& r : rows) {
    s += fmt::format("{:<12} {:<11}", r.policy, r.split);
    for (int m = 0; m < env::kNumReportedMetrics; ++m) {
      if (InTable(m)) s += fmt::format(" {:>21}", Cell(r.summary.metrics[m], Scale(m)));
    }
    s += fmt::format(" {:>5} {:>5}\n", r.summary.episodes, r.summary.paths);
  }
  s += "(mean [95% interval, bootstrapped over reference paths]; OS, SR, SPL, nDTW in %, NE and "
       "TL in m)\n";
  return s;
}

std::string FormatComparison(const std::string& a_name, const std::string& b_name,
                             const std::string& split, const env::Comparison& c) {
  std::string s = fmt::format("{} - {}, {} (paired, {} episodes on {} paths):\n", b_name, a_name,
                              split, c.episodes, c.paths);
  for (int m = 0; m < env::kNumReportedMetrics; ++m) {
    const env::PairedDifference& d = c.metrics[m];
    const double k = Scale(m);
    if (!std::isfinite(d.difference.mean)) {
      s += fmt::format("  {:<5} not finite (an unreachable goal in one evaluation only)\n",
                       Label(m));
      continue;
    }
    const int digits = k == 1.0 ? 2 : 1;
    s += fmt::format("  {:<5} {:>+7.{}f} [{:+.{}f}, {:+.{}f}]  p = {:.3f}\n", Label(m),
                     k * d.difference.mean, digits, k * d.difference.low, digits,
                     k * d.difference.high, digits, d.p_value);
  }
  return s;
}

}  // namespace budvln::apps
