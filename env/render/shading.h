// The shading model both backends implement (this file for the ray caster;
// the fragment shader in osmesa_shaders.cc mirrors it line for line, and
// tests/env/render/backend_agreement_test.cc holds them together):
//
//   colour = base_rgb * TextureFactor(texture, u, v) * (ambient + diffuse)
//   diffuse = light_intensity * max(0, n . l) / (1 + light_falloff * d^2)
//
// (Diffuse() below fixes the order of operations) where n is the triangle's
// geometric normal turned toward the camera, l the unit vector to the ceiling
// light of the room on the side of the triangle
// the camera sees, d the distance to that light (no light: diffuse = 0). A
// scene without rooms (a foreign file: habitat's stages, Matterport scans)
// has one light instead, at the eye, for every surface; otherwise it would
// be drawn in flat base colours, its shapes visible only as silhouettes. No
// shadows. Colours are the materials' 8-bit values / 255, written back with
// round-to-nearest and clamping; no gamma curve is applied.
//
// Foreign scenes add what their files carry (scene.h), none of which our
// generated scenes have, so their pictures are unchanged by it:
// - base_rgb is the material's image, filtered trilinearly (ImageLod,
//   SampleImage below) at the triangle's interpolated uvs, when it has one;
// - the vertex colours, interpolated, multiply base_rgb;
// - the interpolated vertex normal, normalised and turned to the side the
//   camera sees (the side of the geometric normal turned toward it), is n
//   in the diffuse term; where the vertices had none, the geometric normal.
// Interpolation is by the hit's barycentric coordinates in the ray caster
// and perspective-correct in the rasterizer: the same values.
//
// Procedural textures use world coordinates projected on the plane the
// normal is most aligned with (TexturePlane), so a floor's planks run along
// x and a wall's paint mottling is continuous across triangles. The noise is
// integer hashing of lattice points (no tables, no std:: random), so both
// backends and every run compute the same values.
//
// Thread safety: pure functions.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "env/scene.h"

namespace budvln::env::shading {

// Texture scales (metres) and contrasts. Named once here; the GLSL shader
// receives the same numbers through osmesa_shaders.cc.
inline constexpr float kPlankWidth = 0.18f;
inline constexpr float kPlankLength = 1.2f;
inline constexpr float kPlankGap = 0.008f;
inline constexpr float kPlankGapShade = 0.45f;
inline constexpr float kPlankBase = 0.8f;
inline constexpr float kPlankSpread = 0.35f;
inline constexpr float kGrainScaleU = 2.f;
inline constexpr float kGrainScaleV = 30.f;
inline constexpr float kGrainContrast = 0.12f;
inline constexpr float kTileSize = 0.4f;
inline constexpr float kGrout = 0.01f;
inline constexpr float kGroutShade = 1.3f;
inline constexpr float kTileBase = 0.92f;
inline constexpr float kTileSpread = 0.16f;
inline constexpr float kCarpetCell = 0.04f;
inline constexpr float kCarpetBase = 0.8f;
inline constexpr float kCarpetSpread = 0.4f;
inline constexpr float kPaintCell = 0.5f;
inline constexpr float kPaintBase = 0.94f;
inline constexpr float kPaintSpread = 0.12f;
// Row salt of the plank offsets (any constant; changing it changes pictures).
inline constexpr int32_t kPlankRowSalt = 7;

// A 32-bit integer hash of a lattice point (wrapping arithmetic).
inline uint32_t Hash(int32_t x, int32_t y) {
  uint32_t h = static_cast<uint32_t>(x) * 0x27d4eb2du ^ static_cast<uint32_t>(y) * 0x165667b1u;
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return h;
}

// Hash mapped to [0, 1).
inline float Hash01(int32_t x, int32_t y) {
  return static_cast<float>(Hash(x, y) >> 8) * (1.f / 16777216.f);
}

// floor() for |x| < 2^31, written with a truncating conversion because
// std::floor does not vectorize without -fno-trapping-math; exact, so it
// equals GLSL's floor() on the same input.
inline float Floor(float x) {
  const float t = static_cast<float>(static_cast<int32_t>(x));
  return t - (t > x ? 1.f : 0.f);
}

inline float Mix(float a, float b, float t) { return a + (b - a) * t; }

// c ? a : b as arithmetic (to within an ulp of a), which the compiler
// vectorizes where it keeps a ternary on a comparison as a branch.
inline float Select(bool c, float a, float b) { return b + (c ? 1.f : 0.f) * (a - b); }

// Smoothly interpolated lattice noise in [0, 1).
inline float ValueNoise(float x, float y) {
  const float fx0 = Floor(x);
  const float fy0 = Floor(y);
  const int32_t i = static_cast<int32_t>(fx0);
  const int32_t j = static_cast<int32_t>(fy0);
  const float fx = x - fx0;
  const float fy = y - fy0;
  const float sx = fx * fx * (3.f - 2.f * fx);
  const float sy = fy * fy * (3.f - 2.f * fy);
  const float a = Mix(Hash01(i, j), Hash01(i + 1, j), sx);
  const float b = Mix(Hash01(i, j + 1), Hash01(i + 1, j + 1), sx);
  return Mix(a, b, sy);
}

// Texture coordinates of world point p on a surface with normal n: the
// plane the normal is most aligned with (floors: x, z; walls facing x: z, y;
// walls facing z: x, y). Written as selections so it vectorizes.
inline void TexturePlane(float nx, float ny, float nz, float px, float py, float pz, float* u,
                         float* v) {
  const float ax = std::fabs(nx), ay = std::fabs(ny), az = std::fabs(nz);
  const bool floor_like = ay >= ax && ay >= az;
  const bool x_facing = ax >= az;
  *u = floor_like ? px : (x_facing ? pz : px);
  *v = floor_like ? pz : py;
}

// The textures, written without branches so the ray caster's per-packet
// loops vectorize; each returns a brightness factor.
inline float Planks(float u, float v) {
  const float row_f = Floor(v / kPlankWidth);
  const int32_t row = static_cast<int32_t>(row_f);
  const float uu = u + Hash01(row, kPlankRowSalt) * kPlankLength;
  const float col_f = Floor(uu / kPlankLength);
  const float fu = uu - col_f * kPlankLength;
  const float fv = v - row_f * kPlankWidth;
  const float grain = ValueNoise(uu * kGrainScaleU, v * kGrainScaleV) - 0.5f;
  const float wood =
      kPlankBase + kPlankSpread * Hash01(static_cast<int32_t>(col_f), row) + kGrainContrast * grain;
  return Select(std::min(fu, fv) < kPlankGap, kPlankGapShade, wood);
}

inline float Tiles(float u, float v) {
  const float iu = Floor(u / kTileSize);
  const float iv = Floor(v / kTileSize);
  const float fu = u - iu * kTileSize;
  const float fv = v - iv * kTileSize;
  const float tile =
      kTileBase + kTileSpread * Hash01(static_cast<int32_t>(iu), static_cast<int32_t>(iv));
  return Select(std::min(fu, fv) < kGrout, kGroutShade, tile);
}

inline float Carpet(float u, float v) {
  return kCarpetBase + kCarpetSpread * ValueNoise(u / kCarpetCell, v / kCarpetCell);
}

inline float Paint(float u, float v) {
  return kPaintBase + kPaintSpread * ValueNoise(u / kPaintCell, v / kPaintCell);
}

// Brightness factor of a texture at (u, v) (the reference definition; the
// ray caster evaluates the same functions per texture over a whole packet).
inline float TextureFactor(Texture texture, float u, float v) {
  switch (texture) {
    case Texture::kPlanks:
      return Planks(u, v);
    case Texture::kTiles:
      return Tiles(u, v);
    case Texture::kCarpet:
      return Carpet(u, v);
    case Texture::kPaint:
      return Paint(u, v);
    case Texture::kPlain:
      break;
  }
  return 1.f;
}

// The diffuse term: light_intensity * max(0, n.l) / (|l| (1 + falloff |l|^2))
// for an unnormalised n.l and |l| = sqrt(d2); written as one division.
// The quotient is computed unconditionally and then selected (a lane that
// faces away from the light may divide by zero; its result is discarded),
// so a loop over lanes has no branch and vectorizes.
inline float Diffuse(float intensity, float falloff, float ndl, float d2, float sqrt_d2) {
  const float q = intensity * ndl / (sqrt_d2 * (1.f + falloff * d2));
  return ndl > 0.f ? q : 0.f;
}

// The mip level of an image texture a pixel reads: the log2 of the number
// of level-0 texels its footprint spans on the surface,
//   lod = log2(texels_per_metre * dist * pixel_angle / max(cos, kMinFootprintCos))
// where dist is the eye-to-point distance, pixel_angle = 2 tan(hfov / 2) /
// width (one pixel's angle at the image centre), cos = |cos| of the angle
// between the ray and the surface normal (a grazing view stretches the
// footprint), texels_per_metre the triangle's level-0 texel density (the
// square root of its area in texels over its area in m^2). Clamped to
// [0, levels - 1]: level 0 is filtered bilinearly, larger footprints blend
// the two nearest levels, so a textured wall seen at 64x64 shows its
// average colours instead of aliased single texels.
inline constexpr float kMinFootprintCos = 0.05f;
// An interpolated vertex normal shorter than this (squared) is none: the
// vertices had no normals, or they cancel; the geometric normal is used.
inline constexpr float kMinNormalLength2 = 1e-12f;

// Its two halves, for callers that compute footprints for many pixels at
// once (the ray caster's packets): ImageLod(...) ==
// LodOfFootprint(Footprint(...), levels), bit for bit.
inline float Footprint(float texels_per_metre, float dist, float pixel_angle, float cos_abs) {
  return texels_per_metre * dist * pixel_angle / std::max(cos_abs, kMinFootprintCos);
}
inline float LodOfFootprint(float footprint, int levels) {
  const float lod = footprint > 1.f ? std::log2(footprint) : 0.f;
  return std::min(lod, static_cast<float>(levels - 1));
}
inline float ImageLod(float texels_per_metre, float dist, float pixel_angle, float cos_abs,
                      int levels) {
  return LodOfFootprint(Footprint(texels_per_metre, dist, pixel_angle, cos_abs), levels);
}

// Texel index i of a row (or column) of n texels, wrapped (glTF samplers).
inline int WrapTexel(int i, int n, Wrap wrap) {
  if (static_cast<unsigned>(i) < static_cast<unsigned>(n)) return i;  // the common case
  switch (wrap) {
    case Wrap::kClamp:
      return std::clamp(i, 0, n - 1);
    case Wrap::kMirror: {
      int m = i % (2 * n);
      if (m < 0) m += 2 * n;
      return m < n ? m : 2 * n - 1 - m;
    }
    case Wrap::kRepeat:
      break;
  }
  const int m = i % n;
  return m < 0 ? m + n : m;
}

// Bilinear sample of one level at (u, v) (texel centres at (i + 0.5) / n),
// channels in [0, 1].
[[gnu::always_inline]] inline void SampleLevel(const MipLevel& level, Wrap wrap_u, Wrap wrap_v,
                                               float u, float v, float out[3]) {
  // A repeating coordinate is first taken into [0, 1) (the same texels, and
  // no division per texel below): only the edge texels then need wrapping.
  if (wrap_u == Wrap::kRepeat) u -= std::floor(u);
  if (wrap_v == Wrap::kRepeat) v -= std::floor(v);
  const float x = u * static_cast<float>(level.width) - 0.5f;
  const float y = v * static_cast<float>(level.height) - 0.5f;
  const float x0f = std::floor(x), y0f = std::floor(y);
  const float fx = x - x0f, fy = y - y0f;
  // Far outside [0, 1] (a broken uv) the index would overflow: wrap first.
  constexpr float kMaxIndex = 1 << 24;
  const int x0 = static_cast<int>(std::clamp(x0f, -kMaxIndex, kMaxIndex));
  const int y0 = static_cast<int>(std::clamp(y0f, -kMaxIndex, kMaxIndex));
  const int xa = WrapTexel(x0, level.width, wrap_u), xb = WrapTexel(x0 + 1, level.width, wrap_u);
  const int ya = WrapTexel(y0, level.height, wrap_v), yb = WrapTexel(y0 + 1, level.height, wrap_v);
  const uint8_t* row_a = level.rgb.data() + static_cast<size_t>(ya) * level.width * 3;
  const uint8_t* row_b = level.rgb.data() + static_cast<size_t>(yb) * level.width * 3;
  for (int c = 0; c < 3; ++c) {
    const float top = Mix(row_a[3 * xa + c], row_a[3 * xb + c], fx);
    const float bottom = Mix(row_b[3 * xa + c], row_b[3 * xb + c], fx);
    out[c] = Mix(top, bottom, fy) * (1.f / 255.f);
  }
}

// Trilinear sample of an image at (u, v) and level `lod` (ImageLod).
[[gnu::always_inline]] inline void SampleImage(const TextureImage& image, float u, float v,
                                               float lod, float out[3]) {
  const int levels = static_cast<int>(image.levels.size());
  const int l0 = std::clamp(static_cast<int>(lod), 0, levels - 1);
  const float f = lod - static_cast<float>(l0);
  SampleLevel(image.levels[l0], image.wrap_u, image.wrap_v, u, v, out);
  if (f > 0.f && l0 + 1 < levels) {
    float next[3];
    SampleLevel(image.levels[l0 + 1], image.wrap_u, image.wrap_v, u, v, next);
    for (int c = 0; c < 3; ++c) out[c] = Mix(out[c], next[c], f);
  }
}

// A colour channel in [0, 1] (values outside are clamped, NaN reads 0) to 8
// bits with round-to-nearest.
inline uint8_t ToByte(float c) {
  float x = c * 255.f + 0.5f;
  x = x > 0.f ? x : 0.f;
  x = x < 255.f ? x : 255.f;
  return static_cast<uint8_t>(static_cast<int32_t>(x));
}

}  // namespace budvln::env::shading
