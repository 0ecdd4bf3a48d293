#include "env/render/embree_renderer.h"

#include <embree3/rtcore.h>
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>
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

using internal::LightColumns;

// Per-frame constants of the shading model, gathered once per view.
struct ShadeParams {
  float ambient;
  float intensity;
  float falloff;
  float max_depth;
  bool eye_light;  // a scene without rooms: the sentinel light is at the eye
};

// What a foreign scene's surfaces add (shading.h): vertex normals, colours
// and images, read per lane. Null for generated scenes, which have none.
struct SurfaceInputs {
  const Scene* scene;
  const std::vector<ImageTriangle>* image_triangles;
  float pixel_angle;  // 2 tan(hfov / 2) / width
};

// sqrt of 16 floats. Spelled with intrinsics because std::sqrt's errno
// semantics keep the compiler from vectorizing it; IEEE square roots are
// correctly rounded at every width, so the result is the same on every ISA.
inline void Sqrt16(const float* in, float* out) {
#if defined(__AVX512F__)
  // The masked form: GCC 12 warns about the unmasked one's undefined operand.
  _mm512_store_ps(out, _mm512_maskz_sqrt_ps(0xffff, _mm512_load_ps(in)));
#elif defined(__AVX__)
  for (int i = 0; i < kLanes; i += 8)
    _mm256_store_ps(out + i, _mm256_sqrt_ps(_mm256_load_ps(in + i)));
#else
  for (int i = 0; i < kLanes; i += 4) _mm_store_ps(out + i, _mm_sqrt_ps(_mm_load_ps(in + i)));
#endif
}

// The shading of shading.h for one packet, as structure-of-arrays passes
// the compiler vectorizes: gather the hit triangles' data, then texture
// and light all 16 lanes at once (each texture only if a lane needs it).
// After changing a loop here, check that it still vectorizes
// (`-fopt-info-vec-missed` on this file): the scalar fallback made shaded
// frames 13% slower at 64x64 (docs/history/benchmarks.md, env: rendering).
struct PacketShader {
  alignas(64) float px[kLanes], py[kLanes], pz[kLanes];
  alignas(64) float nx[kLanes], ny[kLanes], nz[kLanes];  // facing the camera
  alignas(64) float cr[kLanes], cg[kLanes], cb[kLanes];
  alignas(64) float lx[kLanes], ly[kLanes], lz[kLanes];
  alignas(64) float lit[kLanes], u[kLanes], v[kLanes], tex[kLanes];
  alignas(64) float d2[kLanes], dist[kLanes], ndl[kLanes], bright[kLanes];
  alignas(64) int32_t r8[kLanes], g8[kLanes], b8[kLanes];
  alignas(64) int32_t kind[kLanes];
  alignas(64) uint8_t out[3 * kLanes];  // RGB, lane-major, as in the image

  alignas(64) int32_t prim[kLanes], room_front[kLanes], room[kLanes];

  // tris: RenderScene::lookup(); lights: the room lights plus a sentinel.
  void Shade(const RTCRayHit16& packet, const int* hit, const std::vector<ShadeTriangle>& tris,
             const LightColumns& lights, const ShadeParams& sp, const uint8_t* background,
             const SurfaceInputs* surface) {
    const auto miss = static_cast<int32_t>(tris.size() - 1);
    const auto no_room = static_cast<int32_t>(lights.x.size() - 1);
    for (int i = 0; i < kLanes; ++i) {
      prim[i] = hit[i] ? static_cast<int32_t>(packet.hit.primID[i]) : miss;
    }
    // Most packets see a single triangle (coherent primary rays): then its
    // record is broadcast, which keeps the vector passes below free of
    // store-forwarding stalls; otherwise one scalar record load per lane.
    bool uniform = true;
    for (int i = 1; i < kLanes; ++i) uniform &= prim[i] == prim[0];
    if (uniform) {
      const ShadeTriangle& t = tris[prim[0]];
      for (int i = 0; i < kLanes; ++i) {
        nx[i] = t.normal[0];
        ny[i] = t.normal[1];
        nz[i] = t.normal[2];
        cr[i] = t.rgb[0];
        cg[i] = t.rgb[1];
        cb[i] = t.rgb[2];
        room_front[i] = t.room_front;
        room[i] = t.room_back;
        kind[i] = static_cast<int32_t>(t.texture);
      }
    } else {
      for (int i = 0; i < kLanes; ++i) {
        const ShadeTriangle& t = tris[prim[i]];
        nx[i] = t.normal[0];
        ny[i] = t.normal[1];
        nz[i] = t.normal[2];
        cr[i] = t.rgb[0];
        cg[i] = t.rgb[1];
        cb[i] = t.rgb[2];
        room_front[i] = t.room_front;
        room[i] = t.room_back;
        kind[i] = static_cast<int32_t>(t.texture);
      }
    }
    unsigned kinds = 0;
    for (int i = 0; i < kLanes; ++i) {
      const float dx = packet.ray.dir_x[i], dy = packet.ray.dir_y[i], dz = packet.ray.dir_z[i];
      const float dist_t = hit[i] ? packet.ray.tfar[i] : 0.f;
      px[i] = packet.ray.org_x[i] + dist_t * dx;
      py[i] = packet.ray.org_y[i] + dist_t * dy;
      pz[i] = packet.ray.org_z[i] + dist_t * dz;
      const bool front = nx[i] * dx + ny[i] * dy + nz[i] * dz <= 0.f;
      const float s = front ? 1.f : -1.f;
      nx[i] *= s;
      ny[i] *= s;
      nz[i] *= s;
      room[i] = front ? room_front[i] : room[i];
      kinds |= 1u << kind[i];
    }
    if (uniform) {
      const int32_t rf = tris[prim[0]].room_front, rb = tris[prim[0]].room_back;
      const float fx = lights.x[rf], fy = lights.y[rf], fz = lights.z[rf];
      const float bx = lights.x[rb], by = lights.y[rb], bz = lights.z[rb];
      for (int i = 0; i < kLanes; ++i) {
        const bool f = room[i] == rf;
        lx[i] = f ? fx : bx;
        ly[i] = f ? fy : by;
        lz[i] = f ? fz : bz;
        lit[i] = room[i] != no_room || sp.eye_light ? 1.f : 0.f;
      }
    } else {
      for (int i = 0; i < kLanes; ++i) {
        const int32_t r = room[i];
        lx[i] = lights.x[r];
        ly[i] = lights.y[r];
        lz[i] = lights.z[r];
        lit[i] = r != no_room || sp.eye_light ? 1.f : 0.f;
      }
    }
    for (int i = 0; i < kLanes; ++i) {
      shading::TexturePlane(nx[i], ny[i], nz[i], px[i], py[i], pz[i], &u[i], &v[i]);
      tex[i] = 1.f;
    }
    ApplyTexture<Texture::kPlanks, shading::Planks>(kinds);
    ApplyTexture<Texture::kTiles, shading::Tiles>(kinds);
    ApplyTexture<Texture::kCarpet, shading::Carpet>(kinds);
    ApplyTexture<Texture::kPaint, shading::Paint>(kinds);
    if (surface != nullptr) ApplySurface(packet, hit, tris, *surface);
    for (int i = 0; i < kLanes; ++i) {
      const float x = lx[i] - px[i], y = ly[i] - py[i], z = lz[i] - pz[i];
      d2[i] = x * x + y * y + z * z;
      ndl[i] = lit[i] * (nx[i] * x + ny[i] * y + nz[i] * z);
    }
    Sqrt16(d2, dist);
    // Three passes, so that each vectorizes: the brightness, the bytes of
    // each channel, then the interleaving into RGB.
    for (int i = 0; i < kLanes; ++i) {
      bright[i] = tex[i] *
                  (sp.ambient + shading::Diffuse(sp.intensity, sp.falloff, ndl[i], d2[i], dist[i]));
    }
    // (The channels are held as int32, not uint8: 16 bytes are a quarter
    // of a 64-byte vector, too few lanes for GCC to vectorize the loop.)
    const int32_t bg_r = background[0], bg_g = background[1], bg_b = background[2];
    for (int i = 0; i < kLanes; ++i) {
      const int32_t r = shading::ToByte(cr[i] * bright[i]);
      const int32_t g = shading::ToByte(cg[i] * bright[i]);
      const int32_t b = shading::ToByte(cb[i] * bright[i]);
      r8[i] = hit[i] ? r : bg_r;
      g8[i] = hit[i] ? g : bg_g;
      b8[i] = hit[i] ? b : bg_b;
    }
    for (int i = 0; i < kLanes; ++i) {
      out[3 * i + 0] = static_cast<uint8_t>(r8[i]);
      out[3 * i + 1] = static_cast<uint8_t>(g8[i]);
      out[3 * i + 2] = static_cast<uint8_t>(b8[i]);
    }
  }

  // What a foreign scene's surfaces add (shading.h), in passes over the
  // lanes: the images' colours, then per lane the vertex colours and the
  // interpolated vertex normal turned to the seen side, by the hit's
  // barycentric coordinates. Kept out of Shade, whose loops are the
  // generated scenes' hot path.
  [[gnu::noinline]] void ApplySurface(const RTCRayHit16& packet, const int* hit,
                                      const std::vector<ShadeTriangle>& tris,
                                      const SurfaceInputs& in) {
    const Scene& s = *in.scene;
    if (!s.images.empty()) ApplyImages(packet, hit, tris, in);
    if (s.colors.empty() && s.normals.empty()) return;
    for (int i = 0; i < kLanes; ++i) {
      if (!hit[i]) continue;
      const auto& tri = s.triangles[prim[i]];
      const float b1 = packet.hit.u[i], b2 = packet.hit.v[i];
      const float b0 = 1.f - b1 - b2;
      const auto mix3 = [&](const Vec3f& a, const Vec3f& b, const Vec3f& c, int k) {
        return b0 * a[k] + b1 * b[k] + b2 * c[k];
      };
      if (!s.colors.empty()) {
        const Vec3f &ca = s.colors[tri[0]], &cb_ = s.colors[tri[1]], &cc = s.colors[tri[2]];
        cr[i] *= mix3(ca, cb_, cc, 0);
        cg[i] *= mix3(ca, cb_, cc, 1);
        cb[i] *= mix3(ca, cb_, cc, 2);
      }
      if (!s.normals.empty()) {
        const Vec3f &na = s.normals[tri[0]], &nb = s.normals[tri[1]], &nc = s.normals[tri[2]];
        float sx = mix3(na, nb, nc, 0), sy = mix3(na, nb, nc, 1), sz = mix3(na, nb, nc, 2);
        const float len2 = sx * sx + sy * sy + sz * sz;
        if (len2 > shading::kMinNormalLength2) {
          const float sign = sx * nx[i] + sy * ny[i] + sz * nz[i] < 0.f ? -1.f : 1.f;
          const float inv = sign / std::sqrt(len2);
          nx[i] = sx * inv;
          ny[i] = sy * inv;
          nz[i] = sz * inv;
        }
      }
    }
  }

  // The image colour of every lane whose triangle's material has one: the
  // uvs and footprints of all 16 lanes in vector passes (a lane without an
  // image reads zeros and is skipped after), then per lane its level of
  // detail and trilinear sample (shading.h ImageLod, SampleImage; the same
  // operations as one call of each per lane, so the same bits).
  void ApplyImages(const RTCRayHit16& packet, const int* hit,
                   const std::vector<ShadeTriangle>& tris, const SurfaceInputs& in) {
    static constexpr ImageTriangle kNoImage{};
    alignas(64) int32_t image[kLanes];
    alignas(64) float u0[kLanes], u1[kLanes], u2[kLanes], v0[kLanes], v1[kLanes], v2[kLanes];
    alignas(64) float density[kLanes], len2[kLanes], len[kLanes], tu[kLanes], tv[kLanes];
    alignas(64) float footprint[kLanes];
    bool any = false;
    for (int i = 0; i < kLanes; ++i) {
      image[i] = hit[i] ? tris[prim[i]].image : -1;
      any |= image[i] >= 0;
      const ImageTriangle& it = image[i] >= 0 ? (*in.image_triangles)[prim[i]] : kNoImage;
      u0[i] = it.uv[0][0];
      v0[i] = it.uv[0][1];
      u1[i] = it.uv[1][0];
      v1[i] = it.uv[1][1];
      u2[i] = it.uv[2][0];
      v2[i] = it.uv[2][1];
      density[i] = it.texel_density;
    }
    if (!any) return;
    for (int i = 0; i < kLanes; ++i) {
      const float dx = packet.ray.dir_x[i], dy = packet.ray.dir_y[i], dz = packet.ray.dir_z[i];
      len2[i] = dx * dx + dy * dy + dz * dz;
    }
    Sqrt16(len2, len);
    for (int i = 0; i < kLanes; ++i) {
      const float b1 = packet.hit.u[i], b2 = packet.hit.v[i];
      const float b0 = 1.f - b1 - b2;
      tu[i] = b0 * u0[i] + b1 * u1[i] + b2 * u2[i];
      tv[i] = b0 * v0[i] + b1 * v1[i] + b2 * v2[i];
      const float dx = packet.ray.dir_x[i], dy = packet.ray.dir_y[i], dz = packet.ray.dir_z[i];
      const float cos_abs = std::fabs(nx[i] * dx + ny[i] * dy + nz[i] * dz) / len[i];
      footprint[i] =
          shading::Footprint(density[i], packet.ray.tfar[i] * len[i], in.pixel_angle, cos_abs);
    }
    for (int i = 0; i < kLanes; ++i) {
      if (image[i] < 0) continue;
      const TextureImage& img = in.scene->images[image[i]];
      const float lod = shading::LodOfFootprint(footprint[i], static_cast<int>(img.levels.size()));
      float rgb[3];
      shading::SampleImage(img, tu[i], tv[i], lod, rgb);
      cr[i] = rgb[0];
      cg[i] = rgb[1];
      cb[i] = rgb[2];
    }
  }

  template <Texture kKind, float (*kFn)(float, float)>
  void ApplyTexture(unsigned kinds) {
    if ((kinds & (1u << static_cast<int>(kKind))) == 0) return;
    // tex starts at 1 and one texture applies per lane, so multiplying by
    // the factor or by 1 is exact; it also keeps the loop free of the
    // conditional store GCC makes of `tex = match ? f : tex`, which stops
    // the loop from vectorizing.
    alignas(64) float f[kLanes];
    for (int i = 0; i < kLanes; ++i) f[i] = kFn(u[i], v[i]);
    for (int i = 0; i < kLanes; ++i) tex[i] *= kind[i] == static_cast<int32_t>(kKind) ? f[i] : 1.f;
  }
};

}  // namespace

EmbreeRenderer::EmbreeRenderer(const RenderConfig& config, std::shared_ptr<const RenderScene> scene)
    : Renderer(config, std::move(scene)) {
  // Per tile column / row, the image-plane offsets and in-image flags of the
  // 16 lanes (lane i is pixel (i % kTile, i / kTile) of its tile).
  const Camera cam = MakeCamera(Pose{}, this->config());
  const int tiles_x = (width() + kTile - 1) / kTile;
  const int tiles_y = (height() + kTile - 1) / kTile;
  lane_right_.resize(static_cast<size_t>(tiles_x) * kLanes);
  lane_col_ok_.resize(lane_right_.size());
  lane_up_.resize(static_cast<size_t>(tiles_y) * kLanes);
  lane_row_ok_.resize(lane_up_.size());
  for (int t = 0; t < tiles_x; ++t) {
    for (int i = 0; i < kLanes; ++i) {
      const int x = t * kTile + i % kTile;
      lane_right_[t * kLanes + i] = cam.PixelRight(std::min(x, width() - 1));
      lane_col_ok_[t * kLanes + i] = x < width() ? -1 : 0;
    }
  }
  for (int t = 0; t < tiles_y; ++t) {
    for (int i = 0; i < kLanes; ++i) {
      const int y = t * kTile + i / kTile;
      lane_up_[t * kLanes + i] = cam.PixelUp(std::min(y, height() - 1));
      lane_row_ok_[t * kLanes + i] = y < height() ? -1 : 0;
    }
  }
  for (const Vec3f& l : lights()) {
    light_columns_.x.push_back(l[0]);
    light_columns_.y.push_back(l[1]);
    light_columns_.z.push_back(l[2]);
  }
  // The sentinel of surfaces without a room: unlit, or in a scene without
  // rooms the light at the eye (moved there for every view, shading.h).
  for (auto* column : {&light_columns_.x, &light_columns_.y, &light_columns_.z}) {
    column->push_back(0.f);
  }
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
  RTCScene scene = render_scene().embree().handle();
  const std::vector<ShadeTriangle>& tris = render_scene().lookup();
  const ShadeParams sp{
      static_cast<float>(config().ambient), static_cast<float>(config().light_intensity),
      static_cast<float>(config().light_falloff), cam.max_depth_m, lights().empty()};
  if (sp.eye_light) {
    light_columns_.x.back() = cam.origin[0];
    light_columns_.y.back() = cam.origin[1];
    light_columns_.z.back() = cam.origin[2];
  }
  const int w = width();
  const int h = height();
  const SurfaceInputs surface{&render_scene().scene(), &render_scene().image_triangles(),
                              2.f * cam.tan_half_hfov / static_cast<float>(w)};
  [[maybe_unused]] const SurfaceInputs* surface_ptr =
      render_scene().has_surface_attributes() ? &surface : nullptr;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[kLanes];
  alignas(64) int hit[kLanes];
  PacketShader shader;
  // Embree writes only tfar and the hit; the rest of the packet is set once.
  for (int i = 0; i < kLanes; ++i) {
    packet.ray.org_x[i] = cam.origin[0];
    packet.ray.org_y[i] = cam.origin[1];
    packet.ray.org_z[i] = cam.origin[2];
    packet.ray.tnear[i] = cam.near_m;
    packet.ray.time[i] = 0.f;
    packet.ray.mask[i] = ~0u;
    packet.ray.id[i] = static_cast<unsigned>(i);
    packet.ray.flags[i] = 0;
    packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  const float fx = cam.forward[0], fz = cam.forward[2];
  const float rx = cam.right[0], rz = cam.right[2];
  int64_t hits = 0;
  for (int ty = 0; ty < h; ty += kTile) {
    const float* up = &lane_up_[static_cast<size_t>(ty / kTile) * kLanes];
    const int* row_ok = &lane_row_ok_[static_cast<size_t>(ty / kTile) * kLanes];
    for (int tx = 0; tx < w; tx += kTile) {
      const float* right = &lane_right_[static_cast<size_t>(tx / kTile) * kLanes];
      const int* col_ok = &lane_col_ok_[static_cast<size_t>(tx / kTile) * kLanes];
      for (int i = 0; i < kLanes; ++i) {
        valid[i] = row_ok[i] & col_ok[i];
        // up is +Y and forward/right are horizontal (camera.h).
        packet.ray.dir_x[i] = fx + right[i] * rx;
        packet.ray.dir_y[i] = up[i];
        packet.ray.dir_z[i] = fz + right[i] * rz;
        packet.ray.tfar[i] = std::numeric_limits<float>::infinity();
        packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &context, &packet);
      for (int i = 0; i < kLanes; ++i) {
        hit[i] = valid[i] != 0 && packet.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
        hits += hit[i];
      }
      if constexpr (kShade) {
        if (rgb != nullptr)
          shader.Shade(packet, hit, tris, light_columns_, sp, background_, surface_ptr);
        alignas(64) float lane_depth[kLanes];
        for (int i = 0; i < kLanes; ++i) {
          lane_depth[i] = hit[i] ? std::min(packet.ray.tfar[i], sp.max_depth) : sp.max_depth;
        }
        // A tile row is kTile pixels, contiguous in the image: copy it whole.
        const int row_pixels = std::min(kTile, w - tx);
        for (int r = 0; r < kTile && ty + r < h; ++r) {
          const size_t pixel = static_cast<size_t>(ty + r) * w + tx;
          if (depth != nullptr) {
            std::memcpy(depth + pixel, lane_depth + r * kTile, row_pixels * sizeof(float));
          }
          if (rgb != nullptr)
            std::memcpy(rgb + 3 * pixel, shader.out + 3 * r * kTile, 3 * row_pixels);
        }
      }
    }
  }
  return hits;
}

}  // namespace budvln::env
