#include "env/render/camera.h"

#include <cmath>
#include <numbers>

namespace budvln::env {

Camera MakeCamera(const Pose& pose, const RenderConfig& config) {
  // Trigonometry in double, then rounded once, so every backend and thread
  // sees bit-identical camera vectors for the same pose.
  const double yaw = pose.yaw;
  const double s = std::sin(yaw);
  const double c = std::cos(yaw);
  Camera cam;
  cam.origin = {pose.position[0], static_cast<float>(pose.position[1] + config.camera_height_m),
                pose.position[2]};
  cam.forward = {static_cast<float>(-s), 0.f, static_cast<float>(-c)};
  cam.right = {static_cast<float>(c), 0.f, static_cast<float>(-s)};
  cam.up = {0.f, 1.f, 0.f};
  const double half_h = config.hfov_deg * std::numbers::pi / 360.0;
  const double tan_h = std::tan(half_h);
  cam.tan_half_hfov = static_cast<float>(tan_h);
  cam.tan_half_vfov = static_cast<float>(tan_h * config.height / config.width);
  cam.width = config.width;
  cam.height = config.height;
  cam.near_m = static_cast<float>(config.near_m);
  cam.max_depth_m = static_cast<float>(config.max_depth_m);
  return cam;
}

}  // namespace budvln::env
