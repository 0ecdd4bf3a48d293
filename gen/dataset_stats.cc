#include "gen/dataset_stats.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cctype>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "core/error.h"
#include "gen/instructions.h"

namespace budvln::env::gen {
namespace {

// Histogram ranges: [lo, lo + bins * width).
constexpr double kPathBinM = 1.0;
constexpr int kPathBins = 25;
constexpr double kStepsBin = 5.0;
constexpr int kStepsBins = 40;
constexpr double kWordsBin = 3.0;
constexpr int kWordsBins = 40;
constexpr size_t kTopWords = 15;

// PNG layout (pixels).
constexpr int kPanelW = 360, kPanelH = 220, kMargin = 30;
constexpr int kPanels = 4;

Histogram MakeHistogram(double width, int bins, const std::vector<double>& values) {
  Histogram h;
  h.width = width;
  h.counts.assign(bins, 0);
  for (double v : values) {
    const int b = std::clamp(static_cast<int>(v / width), 0, bins - 1);
    ++h.counts[b];
  }
  return h;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

void DrawHistogram(cv::Mat* img, int x0, int y0, const Histogram& h, const std::string& title,
                   double mean, double reference) {
  const cv::Scalar axis(60, 60, 60), bar(180, 120, 60), ours(40, 40, 200), theirs(40, 160, 40);
  const int w = kPanelW - 2 * kMargin, hgt = kPanelH - 2 * kMargin;
  const int bx = x0 + kMargin, by = y0 + kPanelH - kMargin;
  cv::line(*img, {bx, by}, {bx + w, by}, axis);
  cv::line(*img, {bx, by}, {bx, by - hgt}, axis);
  const int64_t top = std::max<int64_t>(1, *std::max_element(h.counts.begin(), h.counts.end()));
  const double bw = static_cast<double>(w) / h.counts.size();
  for (size_t i = 0; i < h.counts.size(); ++i) {
    const int bh = static_cast<int>(static_cast<double>(h.counts[i]) / top * hgt);
    cv::rectangle(*img, cv::Point(bx + static_cast<int>(i * bw), by - bh),
                  cv::Point(bx + static_cast<int>((i + 1) * bw) - 1, by), bar, cv::FILLED);
  }
  const double range = h.width * h.counts.size();
  auto mark = [&](double v, const cv::Scalar& c) {
    if (v <= 0) return;
    const int x = bx + static_cast<int>(std::min(v / range, 1.0) * w);
    cv::line(*img, {x, by}, {x, by - hgt}, c, 2);
  };
  mark(mean, ours);
  mark(reference, theirs);
  cv::putText(*img, title, {x0 + kMargin, y0 + kMargin - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.42, axis,
              1, cv::LINE_AA);
  cv::putText(*img, fmt::format("0 .. {:.0f}", range), {bx, by + 16}, cv::FONT_HERSHEY_SIMPLEX,
              0.38, axis, 1, cv::LINE_AA);
}

void DrawTopWords(cv::Mat* img, int x0, int y0, const SplitStats& s) {
  const cv::Scalar axis(60, 60, 60), bar(120, 90, 170);
  cv::putText(*img, s.split + ": top words", {x0 + kMargin, y0 + kMargin - 10},
              cv::FONT_HERSHEY_SIMPLEX, 0.42, axis, 1, cv::LINE_AA);
  if (s.top_words.empty()) return;
  const double top = static_cast<double>(s.top_words.front().second);
  const int row = (kPanelH - 2 * kMargin) / static_cast<int>(kTopWords);
  for (size_t i = 0; i < s.top_words.size(); ++i) {
    const int y = y0 + kMargin + static_cast<int>(i) * row;
    const int len = static_cast<int>(s.top_words[i].second / top * (kPanelW - 3 * kMargin - 60));
    cv::rectangle(*img, cv::Point(x0 + kMargin + 60, y),
                  cv::Point(x0 + kMargin + 60 + len, y + row - 2), bar, cv::FILLED);
    cv::putText(*img, s.top_words[i].first, {x0 + kMargin, y + row - 3}, cv::FONT_HERSHEY_SIMPLEX,
                0.33, axis, 1, cv::LINE_AA);
  }
}

}  // namespace

SplitStats ComputeSplitStats(const std::string& split, const std::vector<Episode>& episodes) {
  SplitStats s;
  s.split = split;
  s.episodes = static_cast<int64_t>(episodes.size());
  std::set<int64_t> trajectories;
  std::set<std::string> scenes;
  std::map<std::string, int64_t> freq;
  std::vector<double> path, steps, words;
  for (const Episode& e : episodes) {
    trajectories.insert(e.trajectory_id);
    scenes.insert(e.scene_id);
    path.push_back(e.geodesic_distance);
    steps.push_back(static_cast<double>(e.gt_actions.size()));
    int n = 0;
    for (const std::string& t : Tokenize(e.instruction_text)) {
      if (!std::isalnum(static_cast<unsigned char>(t[0]))) continue;
      ++freq[t];
      ++n;
    }
    words.push_back(n);
  }
  s.trajectories = static_cast<int64_t>(trajectories.size());
  s.scenes = static_cast<int64_t>(scenes.size());
  s.mean_path_m = Mean(path);
  s.mean_steps = Mean(steps);
  s.mean_words = Mean(words);
  if (!episodes.empty()) {
    s.min_path_m = *std::min_element(path.begin(), path.end());
    s.max_path_m = *std::max_element(path.begin(), path.end());
    s.min_words = *std::min_element(words.begin(), words.end());
    s.max_words = *std::max_element(words.begin(), words.end());
  }
  s.distinct_words = static_cast<int64_t>(freq.size());
  s.path_m = MakeHistogram(kPathBinM, kPathBins, path);
  s.steps = MakeHistogram(kStepsBin, kStepsBins, steps);
  s.words = MakeHistogram(kWordsBin, kWordsBins, words);
  s.top_words.assign(freq.begin(), freq.end());
  std::stable_sort(s.top_words.begin(), s.top_words.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  if (s.top_words.size() > kTopWords) s.top_words.resize(kTopWords);
  return s;
}

std::string FormatStats(const std::vector<SplitStats>& splits) {
  std::string out =
      fmt::format("{:<11}{:>9}{:>7}{:>7}{:>14}{:>12}{:>13}{:>8}\n", "split", "episodes", "paths",
                  "scenes", "path m (R2R)", "steps (R2R)", "words (R2R)", "vocab");
  for (const SplitStats& s : splits) {
    out += fmt::format(
        "{:<11}{:>9}{:>7}{:>7}{:>8.2f} ({:.0f}){:>6.1f} ({:.0f}){:>7.1f} ({:.0f}){:>8}\n", s.split,
        s.episodes, s.trajectories, s.scenes, s.mean_path_m, kR2rMeanPathM, s.mean_steps,
        kR2rMeanSteps, s.mean_words, kR2rMeanWords, s.distinct_words);
    for (const R2rSplitSize& r : kR2rSplitSizes) {
      if (s.split != r.split) continue;
      out += fmt::format("{:<11}{:>9}{:>7}{:>7}   R2R-CE {}\n", "", r.episodes, "",
                         r.scenes < 0 ? std::string("?") : std::to_string(r.scenes), r.split);
    }
    out += fmt::format("{:<11}path {:.1f}..{:.1f} m, words {:.0f}..{:.0f}\n", "", s.min_path_m,
                       s.max_path_m, s.min_words, s.max_words);
  }
  auto row = [&](const char* name, const Histogram SplitStats::*h, const char* unit) {
    out += fmt::format("\n{} histogram ({} per bin):\n", name, unit);
    for (const SplitStats& s : splits) {
      out += fmt::format("  {:<11}", s.split);
      for (int64_t c : (s.*h).counts) out += fmt::format(" {}", c);
      out += "\n";
    }
  };
  row("path length", &SplitStats::path_m, "1 m");
  row("gt steps", &SplitStats::steps, "5 steps");
  row("instruction words", &SplitStats::words, "3 words");
  out += "\nmost frequent words:\n";
  for (const SplitStats& s : splits) {
    out += fmt::format("  {:<11}", s.split);
    for (const auto& [w, c] : s.top_words) out += fmt::format(" {}:{}", w, c);
    out += "\n";
  }
  return out;
}

void WriteStatsPng(const std::vector<SplitStats>& splits, const std::string& path) {
  const int rows = std::max<int>(1, static_cast<int>(splits.size()));
  cv::Mat img(rows * kPanelH, kPanels * kPanelW, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t r = 0; r < splits.size(); ++r) {
    const SplitStats& s = splits[r];
    const int y = static_cast<int>(r) * kPanelH;
    DrawHistogram(&img, 0, y, s.path_m, s.split + ": path (m); red ours, green R2R-CE",
                  s.mean_path_m, kR2rMeanPathM);
    DrawHistogram(&img, kPanelW, y, s.steps, s.split + ": gt steps", s.mean_steps, kR2rMeanSteps);
    DrawHistogram(&img, 2 * kPanelW, y, s.words, s.split + ": instruction words", s.mean_words,
                  kR2rMeanWords);
    DrawTopWords(&img, 3 * kPanelW, y, s);
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    Fail("{}: cannot write PNG: {}", path, e.what());
  }
  if (!ok) Fail("{}: cannot write PNG", path);
}

}  // namespace budvln::env::gen
