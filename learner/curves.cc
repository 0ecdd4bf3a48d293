#include "learner/curves.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.h"

namespace budvln::learner {

namespace {

constexpr int kChartWidth = 420;
constexpr int kChartHeight = 260;
constexpr int kColumns = 3;
constexpr int kMargin = 48;  // room for tick labels
constexpr double kFontScale = 0.4;

const nlohmann::json* Lookup(const nlohmann::json& j, const std::string& dotted) {
  const nlohmann::json* cur = &j;
  std::stringstream ss(dotted);
  for (std::string part; std::getline(ss, part, '.');) {
    if (!cur->is_object()) return nullptr;
    auto it = cur->find(part);
    if (it == cur->end()) return nullptr;
    cur = &*it;
  }
  return cur->is_number() ? cur : nullptr;
}

std::string Short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

void DrawChart(cv::Mat* canvas, cv::Rect area, const std::string& title,
               const std::vector<std::pair<double, double>>& pts) {
  const cv::Scalar ink(40, 40, 40), grid(220, 220, 220), line(180, 90, 20);
  cv::putText(*canvas, title, {area.x + kMargin, area.y + 16}, cv::FONT_HERSHEY_SIMPLEX,
              kFontScale * 1.2, ink, 1, cv::LINE_AA);
  const cv::Rect plot(area.x + kMargin, area.y + 24, area.width - kMargin - 12,
                      area.height - 24 - kMargin / 2 - 8);
  cv::rectangle(*canvas, plot, grid, 1);
  if (pts.empty()) {
    cv::putText(*canvas, "no data", {plot.x + 10, plot.y + plot.height / 2},
                cv::FONT_HERSHEY_SIMPLEX, kFontScale, ink, 1, cv::LINE_AA);
    return;
  }
  double x0 = pts.front().first, x1 = x0, y0 = pts.front().second, y1 = y0;
  for (const auto& [x, y] : pts) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) {
    y0 -= 0.5;
    y1 += 0.5;
  }
  auto to_px = [&](double x, double y) {
    return cv::Point(plot.x + static_cast<int>((x - x0) / (x1 - x0) * plot.width),
                     plot.y + plot.height - static_cast<int>((y - y0) / (y1 - y0) * plot.height));
  };
  for (size_t i = 1; i < pts.size(); ++i) {
    cv::line(*canvas, to_px(pts[i - 1].first, pts[i - 1].second),
             to_px(pts[i].first, pts[i].second), line, 1, cv::LINE_AA);
  }
  if (pts.size() == 1) cv::circle(*canvas, to_px(pts[0].first, pts[0].second), 2, line, -1);
  cv::putText(*canvas, Short(y1), {area.x + 4, plot.y + 8}, cv::FONT_HERSHEY_SIMPLEX, kFontScale,
              ink, 1, cv::LINE_AA);
  cv::putText(*canvas, Short(y0), {area.x + 4, plot.y + plot.height}, cv::FONT_HERSHEY_SIMPLEX,
              kFontScale, ink, 1, cv::LINE_AA);
  cv::putText(*canvas, Short(x0), {plot.x, plot.y + plot.height + 14}, cv::FONT_HERSHEY_SIMPLEX,
              kFontScale, ink, 1, cv::LINE_AA);
  cv::putText(*canvas, Short(x1), {plot.x + plot.width - 30, plot.y + plot.height + 14},
              cv::FONT_HERSHEY_SIMPLEX, kFontScale, ink, 1, cv::LINE_AA);
}

std::vector<nlohmann::json> ReadLines(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) Fail("cannot open metrics file '{}'", path.string());
  std::vector<nlohmann::json> out;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.empty()) continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception& e) {
      Fail("{}:{}: not a JSON object: {}", path.string(), n, e.what());
    }
  }
  return out;
}

std::vector<std::pair<double, double>> Series(const std::vector<nlohmann::json>& lines,
                                              const std::string& x, const std::string& y) {
  std::vector<std::pair<double, double>> pts;
  for (const auto& j : lines) {
    const auto* xv = Lookup(j, x);
    const auto* yv = Lookup(j, y);
    if (xv && yv && std::isfinite(xv->get<double>()) && std::isfinite(yv->get<double>())) {
      pts.emplace_back(xv->get<double>(), yv->get<double>());
    }
  }
  return pts;
}

}  // namespace

std::vector<std::pair<double, double>> ReadSeries(const std::filesystem::path& metrics_jsonl,
                                                  const std::string& x, const std::string& y) {
  return Series(ReadLines(metrics_jsonl), x, y);
}

void WriteCurvesPng(const std::filesystem::path& metrics_jsonl, const std::string& x,
                    const std::vector<CurveSpec>& specs, const std::filesystem::path& png) {
  const auto lines = ReadLines(metrics_jsonl);
  const int n = static_cast<int>(specs.size());
  const int cols = std::min(kColumns, std::max(n, 1));
  const int rows = (n + cols - 1) / cols;
  cv::Mat canvas(std::max(rows, 1) * kChartHeight, cols * kChartWidth, CV_8UC3,
                 cv::Scalar(255, 255, 255));
  for (int i = 0; i < n; ++i) {
    const cv::Rect area((i % cols) * kChartWidth, (i / cols) * kChartHeight, kChartWidth,
                        kChartHeight);
    const std::string title = specs[i].title.empty() ? specs[i].y : specs[i].title;
    DrawChart(&canvas, area, title + " vs " + x, Series(lines, x, specs[i].y));
  }
  bool ok = false;
  try {
    ok = cv::imwrite(png.string(), canvas);
  } catch (const cv::Exception& e) {
    Fail("cannot write '{}': {}", png.string(), e.what());
  }
  if (!ok) Fail("cannot write '{}'", png.string());
}

}  // namespace budvln::learner
