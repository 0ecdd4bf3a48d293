#include "env/render/video.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "core/error.h"

namespace budvln::env {

namespace {

// Text overlay: OpenCV's Hershey simplex font, scaled with the image.
constexpr double kReferenceWidth = 640.0;  // image width at which kFontScale applies
constexpr double kFontScale = 0.6;
constexpr int kMarginPx = 6;
constexpr double kBandDarkening = 0.35;  // band keeps this share of the picture
constexpr int kMaxBandDivisor = 3;       // the band covers at most 1/3 of the height

double Wrap(double angle) {
  while (angle > std::numbers::pi) angle -= 2 * std::numbers::pi;
  while (angle <= -std::numbers::pi) angle += 2 * std::numbers::pi;
  return angle;
}

Pose MakePose(const Vec3d& p, double yaw) {
  return {{static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])},
          static_cast<float>(Wrap(yaw))};
}

}  // namespace

double YawOfQuaternion(const std::array<double, 4>& q) { return 2.0 * std::atan2(q[1], q[3]); }

std::vector<Pose> PosesAlongPath(const std::vector<Vec3d>& path, double start_yaw, double step_m,
                                 double turn_deg) {
  if (!(step_m > 0) || !(turn_deg > 0)) {
    Fail("PosesAlongPath: step ({}) and turn ({}) must be positive", step_m, turn_deg);
  }
  std::vector<Pose> poses;
  if (path.empty()) return poses;
  const double turn = turn_deg * std::numbers::pi / 180.0;
  Vec3d at = path[0];
  double yaw = start_yaw;
  poses.push_back(MakePose(at, yaw));
  for (size_t k = 1; k < path.size(); ++k) {
    const Vec3d& to = path[k];
    const double dx = to[0] - at[0], dz = to[2] - at[2];
    const double dist = std::hypot(dx, dz);
    if (dist > 0) {
      // Heading of direction (dx, dz): yaw 0 faces -Z, positive turns left.
      const double want = std::atan2(-dx, -dz);
      for (double err = Wrap(want - yaw); std::fabs(err) > 1e-9; err = Wrap(want - yaw)) {
        yaw += std::clamp(err, -turn, turn);
        poses.push_back(MakePose(at, yaw));
      }
    }
    const int steps = static_cast<int>(std::ceil(dist / step_m));
    const Vec3d from = at;
    for (int s = 1; s <= steps; ++s) {
      const double f = static_cast<double>(s) / steps;
      at = {from[0] + f * (to[0] - from[0]), from[1] + f * (to[1] - from[1]),
            from[2] + f * (to[2] - from[2])};
      poses.push_back(MakePose(at, yaw));
    }
    at = to;
  }
  return poses;
}

void OverlayText(std::span<uint8_t> rgb, int width, int height, const std::string& text) {
  BUDVLN_CHECK_EQ(rgb.size(), static_cast<size_t>(width) * height * 3);
  cv::Mat image(height, width, CV_8UC3, rgb.data());
  const double scale = kFontScale * width / kReferenceWidth;
  const int thickness = 1;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  int baseline = 0;
  const int line_h =
      cv::getTextSize("Ag", font, scale, thickness, &baseline).height + baseline + kMarginPx / 2;
  // Greedy word wrap to the image width.
  std::vector<std::string> lines;
  std::istringstream words(text);
  std::string word, line;
  while (words >> word) {
    const std::string candidate = line.empty() ? word : fmt::format("{} {}", line, word);
    if (!line.empty() && cv::getTextSize(candidate, font, scale, thickness, &baseline).width >
                             width - 2 * kMarginPx) {
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
  }
  if (!line.empty()) lines.push_back(line);
  const int max_lines = std::max(1, (height / kMaxBandDivisor) / std::max(line_h, 1));
  if (static_cast<int>(lines.size()) > max_lines) lines.resize(max_lines);
  const int band = std::min(height, static_cast<int>(lines.size()) * line_h + kMarginPx);
  cv::Mat top = image(cv::Rect(0, 0, width, band));
  top.convertTo(top, -1, kBandDarkening, 0);
  for (size_t i = 0; i < lines.size(); ++i) {
    cv::putText(image, lines[i], {kMarginPx, static_cast<int>(i + 1) * line_h}, font, scale,
                cv::Scalar(255, 255, 255), thickness, cv::LINE_AA);
  }
}

struct VideoFile::Impl {
  cv::VideoWriter writer;
  cv::Mat bgr;
};

VideoFile::VideoFile(const std::string& path, int width, int height, double fps)
    : impl_(std::make_unique<Impl>()), path_(path), width_(width), height_(height) {
  const auto ends_with = [&](const char* ext) {
    const std::string e = ext;
    return path.size() >= e.size() && path.compare(path.size() - e.size(), e.size(), e) == 0;
  };
  int fourcc = 0;
  if (ends_with(".mp4")) {
    fourcc = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  } else if (ends_with(".avi")) {
    fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  } else {
    Fail("{}: unsupported video file type (use .mp4 or .avi)", path);
  }
  try {
    impl_->writer.open(path, fourcc, fps, cv::Size(width, height));
  } catch (const cv::Exception& e) {
    Fail("{}: cannot open video for writing: {}", path, e.what());
  }
  if (!impl_->writer.isOpened()) Fail("{}: cannot open video for writing", path);
}

VideoFile::~VideoFile() {
  if (impl_->writer.isOpened()) impl_->writer.release();
}

void VideoFile::Write(std::span<const uint8_t> rgb) {
  BUDVLN_CHECK_EQ(rgb.size(), static_cast<size_t>(width_) * height_ * 3);
  const cv::Mat view(height_, width_, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::cvtColor(view, impl_->bgr, cv::COLOR_RGB2BGR);
  try {
    impl_->writer.write(impl_->bgr);
  } catch (const cv::Exception& e) {
    Fail("{}: cannot write a frame: {}", path_, e.what());
  }
}

void VideoFile::Close() {
  try {
    impl_->writer.release();
  } catch (const cv::Exception& e) {
    Fail("{}: cannot finish the video: {}", path_, e.what());
  }
}

}  // namespace budvln::env
