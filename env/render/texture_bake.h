// Baking a generated scene's procedural patterns (shading.h: planks, tiles,
// carpet, paint) into images with texture coordinates, as a viewer or
// habitat-sim needs them: the textured twin of a generated house, for
// exporting it and for measuring the renderers on textured scenes.
//
// Each patterned material gets one image of `period_m` x `period_m` metres
// of its pattern at `texels_per_m` (rounded up to whole texels), in the material's colour (texel =
// the renderer's base colour times the pattern's brightness at the texel's centre, as 8-bit sRGB),
// repeated over its surfaces. A vertex's uv is its position on the plane its face is most aligned
// with (shading.h TexturePlane, the plane the renderer textures it on) divided by the period, so a
// baked surface shows the pattern it showed before, filtered, with a seam every period_m (the
// patterns are not periodic). Plain materials keep their colour and get no image.
//
// Thread safety: a pure function.
#pragma once

#include "env/scene.h"

namespace budvln::env {

struct BakeOptions {
  float period_m = 4.f;
  int texels_per_m = 128;
};

// `scene` with uvs for every vertex (a vertex used by faces on different
// planes is split), an image per patterned material, and those materials'
// texture set to kPlain. Throws Error on options out of range (a period
// not above 0, a resolution outside [1, 4096] texels/m, an image above
// 16384 texels a side).
Scene BakeTextures(const Scene& scene, const BakeOptions& options = {});

}  // namespace budvln::env
