#include "env/render/embree_renderer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "env/render/embree_scene.h"
#include "env/render/flush_denormals.h"
#include "env/render/shading.h"

namespace budvln::env {

namespace {

// A packet is a kTile x kTile block of pixels: 16 rays, Embree's widest
// packet, and the most coherent shape for primary rays.
constexpr int kTile = 4;
constexpr int kLanes = kTile * kTile;
static_assert(kLanes == 16, "rtcIntersect16 packets");

// Per-frame constants of the shading model, gathered once per view.
struct ShadeParams {
  float ambient;
  float intensity;
  float falloff;
  float max_depth;
};

inline void ShadeHit(const ShadeTriangle& tri, const Vec3f* lights, const ShadeParams& sp,
                     const float p[3], const float dir[3], uint8_t* out) {
  const float dn = tri.normal[0] * dir[0] + tri.normal[1] * dir[1] + tri.normal[2] * dir[2];
  const bool front = dn <= 0.f;
  const float sign = front ? 1.f : -1.f;
  const int room = front ? tri.room_front : tri.room_back;
  float u, v;
  shading::TexturePlane(tri.normal, p, &u, &v);
  const float tex = shading::TextureFactor(tri.texture, u, v);
  float diffuse = 0.f;
  if (room >= 0) {
    const Vec3f& l = lights[room];
    const float lx = l[0] - p[0];
    const float ly = l[1] - p[1];
    const float lz = l[2] - p[2];
    const float d2 = lx * lx + ly * ly + lz * lz;
    const float ndl = sign * (tri.normal[0] * lx + tri.normal[1] * ly + tri.normal[2] * lz);
    if (ndl > 0.f) diffuse = sp.intensity * ndl / std::sqrt(d2) / (1.f + sp.falloff * d2);
  }
  const float k = tex * (sp.ambient + diffuse);
  out[0] = shading::ToByte(tri.rgb[0] * k);
  out[1] = shading::ToByte(tri.rgb[1] * k);
  out[2] = shading::ToByte(tri.rgb[2] * k);
}

}  // namespace

EmbreeRenderer::EmbreeRenderer(const RenderConfig& config, std::shared_ptr<const RenderScene> scene)
    : Renderer(config, std::move(scene)) {
  const Camera cam = MakeCamera(Pose{}, this->config());
  pixel_right_.resize(width());
  pixel_up_.resize(height());
  for (int x = 0; x < width(); ++x) pixel_right_[x] = cam.PixelRight(x);
  for (int y = 0; y < height(); ++y) pixel_up_[y] = cam.PixelUp(y);
  for (int k = 0; k < 3; ++k)
    background_[k] = static_cast<uint8_t>(this->config().background_rgb[k]);
}

void EmbreeRenderer::DrawView(const Camera& camera, uint8_t* rgb, float* depth) {
  Trace<true>(camera, rgb, depth);
}

int64_t EmbreeRenderer::TraceOnly(const Pose& pose) {
  ScopedFlushDenormals ftz;
  return Trace<false>(MakeCamera(pose, config()), nullptr, nullptr);
}

template <bool kShade>
int64_t EmbreeRenderer::Trace(const Camera& cam, uint8_t* rgb, float* depth) {
  const RTCScene scene = render_scene().embree().handle();
  const ShadeTriangle* tris = render_scene().triangles().data();
  const Vec3f* lights = this->lights().data();
  const ShadeParams sp{static_cast<float>(config().ambient),
                       static_cast<float>(config().light_intensity),
                       static_cast<float>(config().light_falloff), cam.max_depth_m};
  const int w = width();
  const int h = height();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[kLanes];
  int64_t hits = 0;
  for (int ty = 0; ty < h; ty += kTile) {
    for (int tx = 0; tx < w; tx += kTile) {
      for (int i = 0; i < kLanes; ++i) {
        const int x = tx + i % kTile;
        const int y = ty + i / kTile;
        valid[i] = (x < w && y < h) ? -1 : 0;
        const float a = pixel_right_[std::min(x, w - 1)];
        const float b = pixel_up_[std::min(y, h - 1)];
        packet.ray.org_x[i] = cam.origin[0];
        packet.ray.org_y[i] = cam.origin[1];
        packet.ray.org_z[i] = cam.origin[2];
        // up is +Y and forward/right are horizontal (camera.h).
        packet.ray.dir_x[i] = cam.forward[0] + a * cam.right[0];
        packet.ray.dir_y[i] = b;
        packet.ray.dir_z[i] = cam.forward[2] + a * cam.right[2];
        packet.ray.tnear[i] = cam.near_m;
        packet.ray.tfar[i] = std::numeric_limits<float>::infinity();
        packet.ray.time[i] = 0.f;
        packet.ray.mask[i] = ~0u;
        packet.ray.id[i] = static_cast<unsigned>(i);
        packet.ray.flags[i] = 0;
        packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &context, &packet);
      for (int i = 0; i < kLanes; ++i) {
        if (valid[i] == 0) continue;
        const bool hit = packet.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
        hits += hit;
        if constexpr (kShade) {
          const size_t pixel = static_cast<size_t>(ty + i / kTile) * w + (tx + i % kTile);
          const float t = packet.ray.tfar[i];
          if (depth != nullptr) depth[pixel] = hit ? std::min(t, sp.max_depth) : sp.max_depth;
          if (rgb == nullptr) continue;
          uint8_t* out = rgb + 3 * pixel;
          if (!hit) {
            out[0] = background_[0];
            out[1] = background_[1];
            out[2] = background_[2];
            continue;
          }
          const float dir[3] = {packet.ray.dir_x[i], packet.ray.dir_y[i], packet.ray.dir_z[i]};
          const float p[3] = {cam.origin[0] + t * dir[0], cam.origin[1] + t * dir[1],
                              cam.origin[2] + t * dir[2]};
          ShadeHit(tris[packet.hit.primID[i]], lights, sp, p, dir, out);
        }
      }
    }
  }
  return hits;
}

}  // namespace budvln::env
