// Configuration of the RGB/depth sensor (keys "render.*"). One struct for
// both backends: they share the camera model and the shading model, so the
// same config gives the same pictures whichever backend draws them.
//
// Thread safety: a plain value; copy it freely.
#pragma once

#include <string>
#include <vector>

#include "core/config.h"

namespace budvln::env {

// The backends a Renderer can be made with (render.backend).
inline constexpr char kBackendEmbree[] = "embree";
inline constexpr char kBackendOsmesa[] = "osmesa";

struct RenderConfig {
  // Embree by default: faster than OSMesa/llvmpipe on the CPU at the
  // training resolution, and its cost grows with pixels rather than with
  // triangles (docs/benchmarks.md, "env: rendering").
  std::string backend = kBackendEmbree;
  int width = 64;
  int height = 64;
  // Horizontal field of view; the vertical one follows from the aspect ratio.
  double hfov_deg = 90.0;
  // Camera above the agent's feet (docs/reference.md "The task").
  double camera_height_m = 1.25;
  // Nothing nearer than this is drawn (both backends clip at the same plane).
  double near_m = 0.05;
  // Depth is clipped to [0, max_depth_m]; rays that hit nothing read max_depth_m.
  double max_depth_m = 10.0;
  // Shading: colour = base * texture * (ambient + light_intensity * Lambert *
  // falloff), falloff = 1 / (1 + light_falloff * distance^2).
  double ambient = 0.35;
  double light_intensity = 0.8;
  double light_falloff = 0.04;
  // Each room's light hangs this far below the centre of its ceiling.
  double light_drop_m = 0.2;
  // Colour of pixels that see no geometry.
  std::vector<int> background_rgb = {0, 0, 0};
  // llvmpipe rasterizer threads per OSMesa context (LP_NUM_THREADS); 0 draws
  // in the calling thread, which keeps the process's core budget explicit.
  int osmesa_raster_threads = 0;
};

// The "render" section of the schema.
const config::Section<RenderConfig>& RenderConfigSection();

// Throws Error when the config cannot describe a camera (a background that is
// not three values in [0, 255], near plane beyond the depth range, ...).
void ValidateRenderConfig(const RenderConfig& config);

}  // namespace budvln::env
