// OsmesaRenderer: the rasterizing backend of Renderer (renderer.h), on an
// OSMesa (Mesa llvmpipe) GL 3.3 core context owned by this renderer. The
// scene's triangles are uploaded once, at construction, as a vertex buffer
// with per-triangle (flat) normal, colour, texture and room lights; each view
// is one draw call into an offscreen framebuffer with two colour targets (RGB
// and depth in metres, written by the fragment shader with the shading of
// shading.h), read back straight into the caller's buffers. The projection is
// flipped vertically so GL's bottom-up read-back yields rows top first.
//
// llvmpipe's own rasterizer threads are set by render.osmesa_raster_threads
// (LP_NUM_THREADS, read by Mesa when the first context of the process is
// made; an LP_NUM_THREADS already in the environment wins).
//
// Thread safety: a GL context is current on one thread, so an OsmesaRenderer
// must be made, used and destroyed on one thread (checked). Renderers on
// different threads are independent.
#pragma once

#include <memory>
#include <thread>

#include "env/render/renderer.h"

namespace budvln::env {

class OsmesaRenderer final : public Renderer {
 public:
  // Creates the context, compiles the shaders and uploads the scene. Throws
  // Error when OSMesa cannot make a GL 3.3 core context or a shader fails.
  OsmesaRenderer(const RenderConfig& config, std::shared_ptr<const RenderScene> scene);
  ~OsmesaRenderer() override;

 protected:
  void DrawView(const Camera& camera, uint8_t* rgb, float* depth) override;

 private:
  struct Gl;  // context and GL objects (osmesa_renderer.cc)
  void MakeCurrent();

  std::unique_ptr<Gl> gl_;
  std::thread::id owner_;
};

}  // namespace budvln::env
