// EmbreeRenderer: the ray-casting backend of Renderer (renderer.h). Primary
// rays only, one per pixel centre, traced as 4x4-pixel packets of 16 with
// rtcIntersect16 and RTC_INTERSECT_CONTEXT_FLAG_COHERENT against the shared
// committed scene of the RenderScene, then shaded per hit (shading.h) straight
// into the caller's buffers. Nothing is allocated per frame: the packet lives
// on the stack and the per-lane ray offsets of every tile are computed once.
//
// Thread safety: as Renderer: one thread at a time per EmbreeRenderer (it may
// move between threads); any number of them may share one RenderScene.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "env/render/renderer.h"

namespace budvln::env {

namespace internal {
// The room lights as columns, plus a sentinel at index rooms.size() for
// surfaces without a room (see RenderScene::lookup()).
struct LightColumns {
  std::vector<float> x, y, z;
};
}  // namespace internal

class EmbreeRenderer final : public Renderer {
 public:
  // Throws Error on an invalid config.
  EmbreeRenderer(const RenderConfig& config, std::shared_ptr<const RenderScene> scene);

  // Casts the primary rays of the view from `pose` exactly as Render() does
  // but shades and writes nothing: the ray caster's physical limit, for
  // benchmarks. Returns the number of rays that hit geometry.
  int64_t TraceOnly(const Pose& pose);

 protected:
  void DrawView(const Camera& camera, uint8_t* rgb, float* depth) override;

 private:
  template <bool kShade>
  int64_t Trace(const Camera& camera, uint8_t* rgb, float* depth);

  // Per tile column (row): Camera::PixelRight (PixelUp) of each of the 16
  // lanes, and -1 / 0 for lanes inside / outside the image.
  std::vector<float> lane_right_;
  std::vector<int> lane_col_ok_;
  std::vector<float> lane_up_;
  std::vector<int> lane_row_ok_;
  internal::LightColumns light_columns_;
  uint8_t background_[3] = {0, 0, 0};
};

}  // namespace budvln::env
