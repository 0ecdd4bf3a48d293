#include "env/render/texture_bake.h"

#include <cmath>
#include <map>
#include <utility>

#include "core/error.h"
#include "env/render/shading.h"
#include "env/scene_texture.h"

namespace budvln::env {

namespace {

constexpr int kMaxTexelsPerM = 4096;
constexpr int kMaxImageSide = 16384;

Vec3f FaceNormal(const Scene& s, const std::array<uint32_t, 3>& tri) {
  const Vec3f& a = s.vertices[tri[0]];
  const Vec3f& b = s.vertices[tri[1]];
  const Vec3f& c = s.vertices[tri[2]];
  const Vec3f u{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const Vec3f v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  return {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
}

// Which plane TexturePlane picks for normal n: 0 floor-like, 1 facing x,
// 2 facing z.
int PlaneOf(const Vec3f& n) {
  float u, v;
  // The plane is told apart by where a point's x, y, z go: probe with
  // distinct coordinates.
  shading::TexturePlane(n[0], n[1], n[2], 1.f, 2.f, 3.f, &u, &v);
  if (v == 3.f) return 0;   // (x, z)
  return u == 3.f ? 1 : 2;  // (z, y) or (x, y)
}

// side x side texels covering period_m x period_m metres of the pattern.
MipLevel BakePattern(const Material& m, int side, float period_m) {
  MipLevel level;
  level.width = side;
  level.height = side;
  level.rgb.resize(static_cast<size_t>(side) * side * 3);
  const float step = period_m / static_cast<float>(side);
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) {
      const float f = shading::TextureFactor(m.texture, (static_cast<float>(x) + 0.5f) * step,
                                             (static_cast<float>(y) + 0.5f) * step);
      uint8_t* out = level.rgb.data() + (static_cast<size_t>(y) * side + x) * 3;
      for (int c = 0; c < 3; ++c)
        out[c] = shading::ToByte(static_cast<float>(m.rgb[c]) / 255.f * f);
    }
  }
  return level;
}

}  // namespace

Scene BakeTextures(const Scene& scene, const BakeOptions& options) {
  if (!(options.period_m > 0.f) || !std::isfinite(options.period_m)) {
    Fail("bake: period_m must be > 0 (got {})", options.period_m);
  }
  if (options.texels_per_m < 1 || options.texels_per_m > kMaxTexelsPerM) {
    Fail("bake: texels_per_m must be in [1, {}] (got {})", kMaxTexelsPerM, options.texels_per_m);
  }
  const double side_f = std::ceil(static_cast<double>(options.period_m) * options.texels_per_m);
  if (side_f > kMaxImageSide) {
    Fail("bake: a {} m period at {} texels/m is a {:.0f}-texel image, above {}", options.period_m,
         options.texels_per_m, side_f, kMaxImageSide);
  }
  const int side = static_cast<int>(side_f);
  Scene out = scene;
  out.images.clear();
  out.normals.clear();
  out.colors.clear();
  // One image per patterned material, in material order.
  for (Material& m : out.materials) {
    if (m.texture == Texture::kPlain) continue;
    out.images.push_back(MakeTexture(BakePattern(m, side, options.period_m), {1, 1, 1},
                                     Wrap::kRepeat, Wrap::kRepeat, "baked " + m.name));
    m.image = static_cast<int32_t>(out.images.size() - 1);
    m.texture = Texture::kPlain;
  }
  // Vertices per (original vertex, plane): the uv depends on the plane.
  out.vertices.clear();
  out.uvs.clear();
  std::map<std::pair<uint32_t, int>, uint32_t> split;
  const float inv_period = 1.f / options.period_m;
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const auto& tri = scene.triangles[t];
    const Vec3f n = FaceNormal(scene, tri);
    const int plane = PlaneOf(n);
    for (int k = 0; k < 3; ++k) {
      const auto [it, fresh] =
          split.try_emplace({tri[k], plane}, static_cast<uint32_t>(out.vertices.size()));
      if (fresh) {
        const Vec3f& p = scene.vertices[tri[k]];
        float u, v;
        shading::TexturePlane(n[0], n[1], n[2], p[0], p[1], p[2], &u, &v);
        out.vertices.push_back(p);
        out.uvs.push_back({u * inv_period, v * inv_period});
      }
      out.triangles[t][k] = it->second;
    }
  }
  return out;
}

}  // namespace budvln::env
