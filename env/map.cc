#include "env/map.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace budvln::env {
namespace {

// Colours (BGR) of the layers.
const cv::Scalar kBackground(255, 255, 255);
const cv::Scalar kNavMain(170, 225, 170);
const cv::Scalar kNavOther(215, 215, 215);
const cv::Scalar kRoomLine(90, 90, 90);
const cv::Scalar kObject(60, 110, 170);
const cv::Scalar kReference(200, 90, 30);
const cv::Scalar kAgent(40, 40, 220);
const cv::Scalar kStart(40, 160, 40);
const cv::Scalar kGoal(30, 30, 200);
constexpr int kLineWidth = 2;
constexpr int kPointRadius = 5;
constexpr double kFontScale = 0.4;
// Largest image side we draw (pixels), to keep a bad scale from allocating gigabytes.
constexpr double kMaxSide = 16384;

}  // namespace

std::array<int, 2> DrawTopDownMap(const MapLayers& layers, const MapOptions& options,
                                  const std::string& path) {
  if (layers.scene == nullptr) Fail("{}: no scene to draw", path);
  if (!(options.pixels_per_metre > 0) || options.margin_px < 0) {
    Fail("map: --scale must be positive and the margin non-negative");
  }
  const Aabb& b = layers.scene->bounds;
  const double s = options.pixels_per_metre;
  const double w = (b.max[0] - b.min[0]) * s + 2 * options.margin_px;
  const double h = (b.max[2] - b.min[2]) * s + 2 * options.margin_px;
  if (!(w >= 1 && h >= 1) || w > kMaxSide || h > kMaxSide) {
    Fail("{}: a {}x{} pixel map is out of range (scene bounds or --scale)", path, w, h);
  }
  cv::Mat img(static_cast<int>(h), static_cast<int>(w), CV_8UC3, kBackground);
  auto px = [&](double x, double z) {
    return cv::Point(static_cast<int>(std::lround((x - b.min[0]) * s + options.margin_px)),
                     static_cast<int>(std::lround((z - b.min[2]) * s + options.margin_px)));
  };

  if (layers.navmesh != nullptr) {
    const int32_t main = layers.navmesh->largest_island();
    // Polygons() and the islands are in the same order: ground polygons of the tile.
    const auto polygons = layers.navmesh->Polygons();
    const auto islands = layers.navmesh->PolygonIslands();
    for (size_t i = 0; i < polygons.size(); ++i) {
      std::vector<cv::Point> pts;
      for (const Vec3f& v : polygons[i]) pts.push_back(px(v[0], v[2]));
      cv::fillConvexPoly(img, pts, islands[i] == main ? kNavMain : kNavOther, cv::LINE_AA);
    }
  }
  for (const Room& room : layers.scene->rooms) {
    std::vector<cv::Point> pts;
    double cx = 0, cz = 0;
    for (const auto& p : room.floor_polygon) {
      pts.push_back(px(p[0], p[1]));
      cx += p[0] / room.floor_polygon.size();
      cz += p[1] / room.floor_polygon.size();
    }
    if (!pts.empty()) {
      cv::polylines(img, pts, /*isClosed=*/true, kRoomLine, 1, cv::LINE_AA);
      cv::putText(img, room.type, px(cx, cz), cv::FONT_HERSHEY_SIMPLEX, kFontScale, kRoomLine, 1,
                  cv::LINE_AA);
    }
  }
  for (const SceneObject& o : layers.scene->objects) {
    cv::rectangle(img, px(o.bbox.min[0], o.bbox.min[2]), px(o.bbox.max[0], o.bbox.max[2]), kObject,
                  1, cv::LINE_AA);
    cv::putText(img, o.category, px(o.bbox.min[0], o.bbox.max[2]), cv::FONT_HERSHEY_SIMPLEX,
                kFontScale, kObject, 1, cv::LINE_AA);
  }
  auto polyline = [&](const std::vector<Vec3d>& path_points, const cv::Scalar& colour) {
    std::vector<cv::Point> pts;
    pts.reserve(path_points.size());
    for (const Vec3d& p : path_points) pts.push_back(px(p[0], p[2]));
    if (pts.size() >= 2) cv::polylines(img, pts, false, colour, kLineWidth, cv::LINE_AA);
    for (const cv::Point& p : pts) cv::circle(img, p, kLineWidth, colour, cv::FILLED);
  };
  polyline(layers.reference_path, kReference);
  polyline(layers.agent_path, kAgent);
  if (layers.goal) {
    const cv::Point g = px((*layers.goal)[0], (*layers.goal)[2]);
    cv::circle(img, g, static_cast<int>(options.success_radius_m * s), kGoal, 1, cv::LINE_AA);
    cv::circle(img, g, kPointRadius, kGoal, cv::FILLED, cv::LINE_AA);
  }
  if (layers.start) {
    cv::circle(img, px((*layers.start)[0], (*layers.start)[2]), kPointRadius, kStart, cv::FILLED,
               cv::LINE_AA);
  }
  try {
    if (!cv::imwrite(path, img)) Fail("{}: cannot write the PNG", path);
  } catch (const cv::Exception& e) {
    Fail("{}: cannot write the PNG ({})", path, e.what());
  }
  return {img.cols, img.rows};
}

}  // namespace budvln::env
