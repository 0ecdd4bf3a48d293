// PNG files of rendered frames (OpenCV imgcodecs behind a small seam).
//
// Thread safety: the functions share no state.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace budvln::env {

// An 8-bit RGB image, HWC, row 0 at the top.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3
};

// Writes `rgb` (width * height * 3 bytes, HWC) as a PNG. Throws Error naming
// the path when it cannot be written.
void WritePng(const std::string& path, std::span<const uint8_t> rgb, int width, int height);

// Reads a PNG (any channel count is converted to RGB). Throws Error naming
// the path when it is missing or not an image.
RgbImage ReadPng(const std::string& path);

// Depth in metres as an 8-bit grey image (0 m black, max_depth_m white).
std::vector<uint8_t> DepthToRgb(std::span<const float> depth, float max_depth_m);

}  // namespace budvln::env
