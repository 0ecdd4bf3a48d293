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

std::string OsmesaVertexShader();
std::string OsmesaFragmentShader();

}  // namespace budvln::env
