// Base-colour images of foreign scenes: decoding (PNG and JPEG through
// OpenCV's imgcodecs), the glTF baseColorFactor baked in, and the mip levels
// the renderers filter with (TextureImage in scene.h).
//
// Colour handling follows glTF: image bytes are sRGB-encoded, the factor is
// linear. A texel becomes srgb(linear(texel) * factor); each mip level
// averages 2x2 texels of the level above in linear light, so a
// checkerboard fades to its true mean brightness, not the darker mean of
// its encoded values.
//
// Thread safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "env/scene.h"

namespace budvln::env {

// sRGB <-> linear for one channel (IEC 61966-2-1).
double SrgbToLinear(double srgb01);
double LinearToSrgb(double linear01);

// Decodes `bytes` (a PNG or JPEG file's content) to RGB level 0. `what`
// names the image in errors (the scene file and the glTF image). Throws
// Error when the bytes are not an image OpenCV can decode.
MipLevel DecodeImage(std::span<const uint8_t> bytes, const std::string& what);

// `level` as a PNG file's bytes (lossless: DecodeImage gives it back).
// Throws Error naming `what` if OpenCV cannot encode it.
std::vector<uint8_t> EncodePng(const MipLevel& level, const std::string& what);

// Level 0 with `factor` (linear RGB) baked in, and every mip level below it.
TextureImage MakeTexture(MipLevel level0, const std::array<double, 3>& factor, Wrap wrap_u,
                         Wrap wrap_v, std::string name);

// Checks what the renderers and the scene file writers rely on in a scene's
// surfaces: normals, uvs and colours empty or one per vertex, uvs finite,
// every material's image in range (and uvs when it has one), every image a
// halving chain of levels down to 1x1 with width * height * 3 bytes each.
// Throws Error prefixed with `what` (a file, or the scene) otherwise.
void CheckSurfaces(const Scene& scene, const std::string& what);

// The glTF sampler wrap mode (33071 clamp to edge, 33648 mirrored repeat,
// anything else repeat, glTF's default).
Wrap WrapOfGl(int gl_wrap);
// And back: the sampler value glTF writes for `wrap`.
int GlOfWrap(Wrap wrap);

}  // namespace budvln::env
