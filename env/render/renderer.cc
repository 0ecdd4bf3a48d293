#include "env/render/renderer.h"

#include "core/error.h"
#include "env/render/embree_renderer.h"
#include "env/render/flush_denormals.h"
#include "env/render/osmesa_renderer.h"

namespace budvln::env {

Renderer::Renderer(const RenderConfig& config, std::shared_ptr<const RenderScene> scene)
    : config_(config), scene_(std::move(scene)) {
  BUDVLN_CHECK(scene_ != nullptr);
  ValidateRenderConfig(config_);
  const float drop = static_cast<float>(config_.light_drop_m);
  for (const Vec3f& a : scene_->light_anchors()) lights_.push_back({a[0], a[1] - drop, a[2]});
}

Renderer::~Renderer() = default;

void Renderer::Render(const Pose& pose, std::span<uint8_t> rgb, std::span<float> depth) {
  BUDVLN_CHECK(!rgb.empty() || !depth.empty()) << "Render() with no output buffer";
  BUDVLN_CHECK(rgb.empty() || rgb.size() == rgb_size());
  BUDVLN_CHECK(depth.empty() || depth.size() == depth_size());
  ScopedFlushDenormals ftz;
  DrawView(MakeCamera(pose, config_), rgb.empty() ? nullptr : rgb.data(),
           depth.empty() ? nullptr : depth.data());
}

void Renderer::RenderBatch(std::span<const Pose> poses, std::span<uint8_t> rgb,
                           std::span<float> depth) {
  BUDVLN_CHECK(!rgb.empty() || !depth.empty()) << "RenderBatch() with no output buffer";
  BUDVLN_CHECK(rgb.empty() || rgb.size() == poses.size() * rgb_size());
  BUDVLN_CHECK(depth.empty() || depth.size() == poses.size() * depth_size());
  ScopedFlushDenormals ftz;
  for (size_t i = 0; i < poses.size(); ++i) {
    DrawView(MakeCamera(poses[i], config_), rgb.empty() ? nullptr : rgb.data() + i * rgb_size(),
             depth.empty() ? nullptr : depth.data() + i * depth_size());
  }
}

std::unique_ptr<Renderer> MakeRenderer(const RenderConfig& config,
                                       std::shared_ptr<const RenderScene> scene) {
  ValidateRenderConfig(config);
  if (config.backend == kBackendOsmesa) {
    return std::make_unique<OsmesaRenderer>(config, std::move(scene));
  }
  return std::make_unique<EmbreeRenderer>(config, std::move(scene));
}

}  // namespace budvln::env
