#include "env/render/osmesa_shaders.h"

#include <spdlog/fmt/fmt.h>

#include "env/render/shading.h"

namespace budvln::env {

namespace {
// A float as a GLSL literal that parses back to the same float.
std::string Glsl(float x) { return fmt::format("{:.9e}", x); }
}  // namespace

std::string OsmesaVertexShader(bool surface) {
  return fmt::format(R"(#version 330 core
#define SURFACE {surface}
layout(location = {}) in vec3 a_pos;
layout(location = {}) in vec3 a_normal;
layout(location = {}) in vec3 a_rgb;
layout(location = {}) in int a_texture;
layout(location = {}) in vec4 a_light_front;  // xyz, w = 1 when the side has a room
layout(location = {}) in vec4 a_light_back;
#if SURFACE
layout(location = {}) in vec3 a_shading_normal;
layout(location = {}) in vec2 a_uv;
layout(location = {}) in vec3 a_color;
layout(location = {}) in float a_texel_density;
out vec3 v_shading_normal;
out vec2 v_uv;
out vec3 v_color;
flat out float v_texel_density;
#endif
uniform mat4 u_view_proj;
out vec3 v_pos;
flat out vec3 v_normal;
flat out vec3 v_rgb;
flat out int v_texture;
flat out vec4 v_light_front;
flat out vec4 v_light_back;
void main() {{
  v_pos = a_pos;
  v_normal = a_normal;
  v_rgb = a_rgb;
  v_texture = a_texture;
  v_light_front = a_light_front;
  v_light_back = a_light_back;
#if SURFACE
  v_shading_normal = a_shading_normal;
  v_uv = a_uv;
  v_color = a_color;
  v_texel_density = a_texel_density;
#endif
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}}
)",
                     kAttrPosition, kAttrNormal, kAttrRgb, kAttrTexture, kAttrLightFront,
                     kAttrLightBack, kAttrShadingNormal, kAttrUv, kAttrColor, kAttrTexelDensity,
                     fmt::arg("surface", surface ? 1 : 0));
}

std::string OsmesaFragmentShader(bool surface) {
  using namespace shading;  // NOLINT: the constants below
  return fmt::format(
      R"(#version 330 core
#define SURFACE {surface}
in vec3 v_pos;
flat in vec3 v_normal;
flat in vec3 v_rgb;
flat in int v_texture;
flat in vec4 v_light_front;
flat in vec4 v_light_back;
#if SURFACE
in vec3 v_shading_normal;
in vec2 v_uv;
in vec3 v_color;
flat in float v_texel_density;
uniform float u_has_image;  // 1: this draw's triangles take their colour from u_image
uniform float u_levels;     // its mip levels
uniform float u_pixel_angle;
uniform sampler2D u_image;
#endif
uniform vec3 u_cam;
uniform vec3 u_forward;
uniform float u_ambient;
uniform float u_intensity;
uniform float u_falloff;
uniform float u_max_depth;
uniform float u_eye_light;  // 1: a scene without rooms, lit from the eye
layout(location = 0) out vec4 o_rgb;
layout(location = 1) out float o_depth;

uint Hash(int x, int y) {{
  uint h = uint(x) * 0x27d4eb2du ^ uint(y) * 0x165667b1u;
  h ^= h >> 15u;
  h *= 0x2c1b3c6du;
  h ^= h >> 12u;
  h *= 0x297a2d39u;
  h ^= h >> 15u;
  return h;
}}
float Hash01(int x, int y) {{ return float(Hash(x, y) >> 8u) * (1.0 / 16777216.0); }}
float ValueNoise(float x, float y) {{
  float fx0 = floor(x);
  float fy0 = floor(y);
  int i = int(fx0);
  int j = int(fy0);
  float fx = x - fx0;
  float fy = y - fy0;
  float sx = fx * fx * (3.0 - 2.0 * fx);
  float sy = fy * fy * (3.0 - 2.0 * fy);
  float a = mix(Hash01(i, j), Hash01(i + 1, j), sx);
  float b = mix(Hash01(i, j + 1), Hash01(i + 1, j + 1), sx);
  return mix(a, b, sy);
}}
float Planks(float u, float v) {{
  float row_f = floor(v / {plank_w});
  int row = int(row_f);
  float uu = u + Hash01(row, {row_salt}) * {plank_l};
  float col_f = floor(uu / {plank_l});
  float fu = uu - col_f * {plank_l};
  float fv = v - row_f * {plank_w};
  float grain = ValueNoise(uu * {grain_u}, v * {grain_v}) - 0.5;
  float wood = {plank_base} + {plank_spread} * Hash01(int(col_f), row) + {grain_c} * grain;
  return (fu < {plank_gap} || fv < {plank_gap}) ? {gap_shade} : wood;
}}
float Tiles(float u, float v) {{
  float iu = floor(u / {tile});
  float iv = floor(v / {tile});
  float fu = u - iu * {tile};
  float fv = v - iv * {tile};
  float tile = {tile_base} + {tile_spread} * Hash01(int(iu), int(iv));
  return (fu < {grout} || fv < {grout}) ? {grout_shade} : tile;
}}
float TextureFactor(int texture, float u, float v) {{
  if (texture == {t_planks}) return Planks(u, v);
  if (texture == {t_tiles}) return Tiles(u, v);
  if (texture == {t_carpet}) return {carpet_base} + {carpet_spread} * ValueNoise(u / {carpet}, v / {carpet});
  if (texture == {t_paint}) return {paint_base} + {paint_spread} * ValueNoise(u / {paint}, v / {paint});
  return 1.0;
}}
void main() {{
  vec3 p = v_pos;
  vec3 n = v_normal;
  vec3 dir = p - u_cam;
  bool front = dot(n, dir) <= 0.0;
  float s = front ? 1.0 : -1.0;
  vec4 light = front ? v_light_front : v_light_back;
  vec3 a = abs(n);
  vec2 uv;
  if (a.y >= a.x && a.y >= a.z) uv = p.xz;
  else if (a.x >= a.z) uv = p.zy;
  else uv = p.xy;
  float tex = TextureFactor(v_texture, uv.x, uv.y);
  vec3 base = v_rgb;
#if SURFACE  // a foreign scene's images, vertex colours and normals
  vec3 seen = s * n;
  {{
    if (u_has_image > 0.5) {{
      float len = length(dir);
      float cos_abs = abs(dot(seen, dir)) / len;
      float footprint = v_texel_density * len * u_pixel_angle / max(cos_abs, {min_cos});
      float lod = min(footprint > 1.0 ? log2(footprint) : 0.0, u_levels - 1.0);
      base = textureLod(u_image, v_uv, lod).rgb;
    }}
    base *= v_color;
    float len2 = dot(v_shading_normal, v_shading_normal);
    if (len2 > {min_normal2}) {{
      seen = v_shading_normal * ((dot(v_shading_normal, seen) < 0.0 ? -1.0 : 1.0) / sqrt(len2));
    }}
  }}
#endif
  float diffuse = 0.0;
  if (light.w > 0.5 || u_eye_light > 0.5) {{
    vec3 l = (light.w > 0.5 ? light.xyz : u_cam) - p;
    float d2 = dot(l, l);
#if SURFACE
    float ndl = dot(seen, l);
#else
    float ndl = s * dot(n, l);
#endif
    if (ndl > 0.0) diffuse = u_intensity * ndl / (sqrt(d2) * (1.0 + u_falloff * d2));
  }}
  o_rgb = vec4(clamp(base * (tex * (u_ambient + diffuse)), 0.0, 1.0), 1.0);
  o_depth = min(dot(dir, u_forward), u_max_depth);
}}
)",
      fmt::arg("plank_w", Glsl(kPlankWidth)), fmt::arg("plank_l", Glsl(kPlankLength)),
      fmt::arg("plank_gap", Glsl(kPlankGap)), fmt::arg("gap_shade", Glsl(kPlankGapShade)),
      fmt::arg("row_salt", kPlankRowSalt), fmt::arg("grain_u", Glsl(kGrainScaleU)),
      fmt::arg("grain_v", Glsl(kGrainScaleV)), fmt::arg("grain_c", Glsl(kGrainContrast)),
      fmt::arg("plank_base", Glsl(kPlankBase)), fmt::arg("plank_spread", Glsl(kPlankSpread)),
      fmt::arg("tile", Glsl(kTileSize)), fmt::arg("grout", Glsl(kGrout)),
      fmt::arg("grout_shade", Glsl(kGroutShade)), fmt::arg("tile_base", Glsl(kTileBase)),
      fmt::arg("tile_spread", Glsl(kTileSpread)), fmt::arg("carpet", Glsl(kCarpetCell)),
      fmt::arg("carpet_base", Glsl(kCarpetBase)), fmt::arg("carpet_spread", Glsl(kCarpetSpread)),
      fmt::arg("paint", Glsl(kPaintCell)), fmt::arg("paint_base", Glsl(kPaintBase)),
      fmt::arg("paint_spread", Glsl(kPaintSpread)),
      fmt::arg("t_planks", static_cast<int>(Texture::kPlanks)),
      fmt::arg("t_tiles", static_cast<int>(Texture::kTiles)),
      fmt::arg("t_carpet", static_cast<int>(Texture::kCarpet)),
      fmt::arg("t_paint", static_cast<int>(Texture::kPaint)),
      fmt::arg("min_cos", Glsl(kMinFootprintCos)), fmt::arg("min_normal2", Glsl(kMinNormalLength2)),
      fmt::arg("surface", surface ? 1 : 0));
}

}  // namespace budvln::env
