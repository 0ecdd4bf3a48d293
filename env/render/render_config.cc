#include "env/render/render_config.h"

#include "core/error.h"

namespace budvln::env {

namespace {
constexpr int kMaxImageSide = 8192;
constexpr double kMaxFovDeg = 170.0;
constexpr int kMaxColour = 255;
constexpr int kMaxRasterThreads = 64;
}  // namespace

const config::Section<RenderConfig>& RenderConfigSection() {
  static const auto* section =
      &(new config::Section<RenderConfig>("render"))
           ->Key("backend", &RenderConfig::backend,
                 "Renderer: embree (ray caster, the fast one) or osmesa (llvmpipe rasterizer)",
                 {.choices = {kBackendEmbree, kBackendOsmesa}})
           .Key("width", &RenderConfig::width, "Image width (pixels)",
                {.min = 1, .max = kMaxImageSide})
           .Key("height", &RenderConfig::height, "Image height (pixels)",
                {.min = 1, .max = kMaxImageSide})
           .Key("hfov_deg", &RenderConfig::hfov_deg,
                "Horizontal field of view (degrees); the vertical one follows the aspect",
                {.min = 1.0, .max = kMaxFovDeg})
           .Key("camera_height_m", &RenderConfig::camera_height_m,
                "Camera height above the agent's feet (m)", {.min = 0.0, .max = 10.0})
           .Key("near_m", &RenderConfig::near_m, "Near clipping plane (m)",
                {.min = 1e-3, .max = 1.0})
           .Key("max_depth_m", &RenderConfig::max_depth_m,
                "Depth is clipped to [0, max_depth_m]; empty pixels read max_depth_m",
                {.min = 0.1, .max = 1000.0})
           .Key("ambient", &RenderConfig::ambient, "Ambient light level", {.min = 0.0, .max = 4.0})
           .Key("light_intensity", &RenderConfig::light_intensity,
                "Intensity of each room's ceiling light (Lambert)", {.min = 0.0, .max = 16.0})
           .Key("light_falloff", &RenderConfig::light_falloff,
                "Light falloff k in 1 / (1 + k d^2) (1/m^2); 0 disables it",
                {.min = 0.0, .max = 100.0})
           .Key("light_drop_m", &RenderConfig::light_drop_m,
                "Distance of a room's light below the ceiling centre (m)", {.min = 0.0, .max = 5.0})
           .Key("background_rgb", &RenderConfig::background_rgb,
                "Colour where no geometry is seen, [r, g, b] in 0..255",
                {.min = 0, .max = kMaxColour})
           .Key("osmesa_raster_threads", &RenderConfig::osmesa_raster_threads,
                "llvmpipe threads per OSMesa context (0: draw in the calling thread)",
                {.min = 0, .max = kMaxRasterThreads});
  return *section;
}

void ValidateRenderConfig(const RenderConfig& c) {
  if (c.backend != kBackendEmbree && c.backend != kBackendOsmesa) {
    Fail("render.backend: unknown backend '{}' (expected {} or {})", c.backend, kBackendEmbree,
         kBackendOsmesa);
  }
  if (c.width < 1 || c.height < 1 || c.width > kMaxImageSide || c.height > kMaxImageSide) {
    Fail("render.width/height: {}x{} is not a valid image size (1..{})", c.width, c.height,
         kMaxImageSide);
  }
  if (!(c.hfov_deg > 0.0 && c.hfov_deg <= kMaxFovDeg)) {
    Fail("render.hfov_deg: {} is outside (0, {}]", c.hfov_deg, kMaxFovDeg);
  }
  if (!(c.near_m > 0.0 && c.near_m < c.max_depth_m)) {
    Fail("render.near_m: {} must be positive and below render.max_depth_m ({})", c.near_m,
         c.max_depth_m);
  }
  if (c.background_rgb.size() != 3) {
    Fail("render.background_rgb: expected 3 values, got {}", c.background_rgb.size());
  }
  for (int v : c.background_rgb) {
    if (v < 0 || v > kMaxColour) Fail("render.background_rgb: {} is outside 0..255", v);
  }
  if (c.ambient < 0.0 || c.light_intensity < 0.0 || c.light_falloff < 0.0) {
    Fail("render: ambient, light_intensity and light_falloff must be non-negative");
  }
}

}  // namespace budvln::env
