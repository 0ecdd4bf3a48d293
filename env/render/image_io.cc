#include "env/render/image_io.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/run_dir.h"
#include "env/scene_texture.h"

namespace budvln::env {

namespace {
constexpr float kMaxByte = 255.f;
}  // namespace

void WritePng(const std::string& path, std::span<const uint8_t> rgb, int width, int height) {
  BUDVLN_CHECK_EQ(rgb.size(), static_cast<size_t>(width) * height * 3);
  // OpenCV wants BGR; the Mat only views the caller's bytes.
  const cv::Mat view(height, width, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    Fail("{}: cannot write PNG: {}", path, e.what());
  }
  if (!ok) Fail("{}: cannot write PNG", path);
}

RgbImage ReadPng(const std::string& path) {
  const std::string bytes = ReadFile(path);  // Error naming the path if it is missing
  MipLevel level =
      DecodeImage({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, path);
  return RgbImage{level.width, level.height, std::move(level.rgb)};
}

std::vector<uint8_t> DepthToRgb(std::span<const float> depth, float max_depth_m) {
  std::vector<uint8_t> out(depth.size() * 3);
  for (size_t i = 0; i < depth.size(); ++i) {
    const float v = std::clamp(depth[i] / max_depth_m, 0.f, 1.f) * kMaxByte + 0.5f;
    out[3 * i] = out[3 * i + 1] = out[3 * i + 2] = static_cast<uint8_t>(v);
  }
  return out;
}

}  // namespace budvln::env
