// GLSL sources of the OSMesa backend: the camera and shading model of
// camera.h and shading.h, written for a GL 3.3 core context. The texture
// constants are formatted in from shading.h, so both backends read them from
// one place.
//
// Thread safety: pure functions.
#pragma once

#include <string>

namespace budvln::env {

// Vertex attribute locations shared by the sources and the vertex layout.
inline constexpr unsigned kAttrPosition = 0;
inline constexpr unsigned kAttrNormal = 1;
inline constexpr unsigned kAttrRgb = 2;
inline constexpr unsigned kAttrTexture = 3;
inline constexpr unsigned kAttrLightFront = 4;
inline constexpr unsigned kAttrLightBack = 5;
inline constexpr unsigned kAttrShadingNormal = 6;  // (0, 0, 0): none, the geometric normal
inline constexpr unsigned kAttrUv = 7;
inline constexpr unsigned kAttrColor = 8;
inline constexpr unsigned kAttrTexelDensity = 9;

// `surface`: the scene has vertex normals, uvs, colours or images
// (RenderScene::has_surface_attributes); without, the shaders are the
// plain model alone, which llvmpipe runs much faster (it would evaluate the
// texture path under a uniform branch for every fragment).
std::string OsmesaVertexShader(bool surface);
std::string OsmesaFragmentShader(bool surface);

}  // namespace budvln::env
