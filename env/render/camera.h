// The pinhole camera both backends share (docs/reference.md "The task"): mounted
// camera_height_m above the agent's feet, looking along the agent's heading
// (yaw 0 faces -Z, a positive yaw turns left), level (no pitch or roll).
//
// Pixel (x, y), row 0 at the top, is sampled at its centre along the
// unnormalised direction
//   forward + PixelRight(x) * right + PixelUp(y) * up,
// whose component along `forward` is 1, so the ray parameter t of a hit is
// its depth (distance along the view axis), the same quantity the
// rasterizer's perspective divide gives.
//
// Thread safety: a plain value.
#pragma once

#include "core/records.h"
#include "env/render/render_config.h"

namespace budvln::env {

struct Camera {
  Vec3f origin{};
  Vec3f forward{};  // unit, horizontal
  Vec3f right{};    // unit, horizontal
  Vec3f up{};       // (0, 1, 0)
  float tan_half_hfov = 1.f;
  float tan_half_vfov = 1.f;  // tan_half_hfov * height / width
  int width = 0;
  int height = 0;
  float near_m = 0.f;
  float max_depth_m = 0.f;

  // Image-plane offsets of pixel centres (at unit distance along forward).
  float PixelRight(int x) const {
    return (2.f * (static_cast<float>(x) + 0.5f) / static_cast<float>(width) - 1.f) * tan_half_hfov;
  }
  float PixelUp(int y) const {
    return (1.f - 2.f * (static_cast<float>(y) + 0.5f) / static_cast<float>(height)) *
           tan_half_vfov;
  }
};

// The camera of an agent standing at `pose` (feet position, yaw in radians).
// The config must have passed ValidateRenderConfig.
Camera MakeCamera(const Pose& pose, const RenderConfig& config);

}  // namespace budvln::env
