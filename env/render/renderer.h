// Renderer: the RGB and depth sensor of an agent. One seam, two backends that
// draw the same pictures (camera.h, shading.h):
//
//   RenderScene (shared, immutable) ---> Renderer (one per thread) ---> caller's buffers
//     "embree": Embree ray caster, 16-ray coherent packets (the default)
//     "osmesa": OSMesa/llvmpipe rasterizer, one GL context per renderer
//
// Typical use, in an actor thread that steps M envs of one scene:
//
//   auto rs = SharedRenderScene(scene);                  // once per scene, any thread
//   auto renderer = MakeRenderer(config, rs);            // once per thread
//   std::vector<uint8_t> rgb(M * renderer->rgb_size());  // once
//   renderer->RenderBatch(poses, rgb, {});               // every step: M frames, no allocation
//
// Output: RGB as height x width x 3 uint8 (HWC, row 0 at the top); depth as
// height x width float metres along the view axis, clipped to
// [0, render.max_depth_m], max_depth_m where nothing is hit. The same scene,
// pose and config give the same bytes on every run and thread count.
//
// Thread safety: a Renderer holds per-thread scratch state (Embree: packet
// and row buffers; OSMesa: a GL context that is current on its thread), so
// one thread uses it at a time and an OSMesa renderer only on the thread that
// made it. Any number of renderers may draw one RenderScene concurrently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "core/records.h"
#include "env/render/camera.h"
#include "env/render/render_config.h"
#include "env/render/render_scene.h"

namespace budvln::env {

class Renderer {
 public:
  virtual ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws the view of an agent at `pose` (feet position, yaw). `rgb` must
  // hold rgb_size() bytes or be empty (not wanted); `depth` depth_size()
  // floats or be empty; at least one is given. A wrong size is a programming
  // error (CHECK). Rendering cannot fail once the renderer exists.
  void Render(const Pose& pose, std::span<uint8_t> rgb, std::span<float> depth);

  // Draws poses.size() views into contiguous buffers: frame i occupies
  // rgb[i * rgb_size(), (i + 1) * rgb_size()) and likewise for depth.
  void RenderBatch(std::span<const Pose> poses, std::span<uint8_t> rgb, std::span<float> depth);

  int width() const { return config_.width; }
  int height() const { return config_.height; }
  size_t rgb_size() const { return static_cast<size_t>(width()) * height() * 3; }
  size_t depth_size() const { return static_cast<size_t>(width()) * height(); }
  const RenderConfig& config() const { return config_; }
  const RenderScene& render_scene() const { return *scene_; }

 protected:
  // Validates the config (throws Error).
  Renderer(const RenderConfig& config, std::shared_ptr<const RenderScene> scene);

  // Draws one view. rgb (rgb_size() bytes) or depth (depth_size() floats)
  // may be null, never both.
  virtual void DrawView(const Camera& camera, uint8_t* rgb, float* depth) = 0;

  // The light of each room: its anchor lowered by render.light_drop_m.
  const std::vector<Vec3f>& lights() const { return lights_; }

 private:
  RenderConfig config_;
  std::shared_ptr<const RenderScene> scene_;
  std::vector<Vec3f> lights_;
};

// A renderer of the backend config.backend for `scene`. Throws Error on an
// invalid config or when the backend cannot start (no OSMesa context, ...).
std::unique_ptr<Renderer> MakeRenderer(const RenderConfig& config,
                                       std::shared_ptr<const RenderScene> scene);

}  // namespace budvln::env
