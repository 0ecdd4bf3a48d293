// Scenes with known answers and image comparisons for the renderer tests.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "env/render/renderer.h"
#include "env/scene.h"

namespace budvln::env::render_testing {

inline constexpr const char* kBackends[] = {kBackendEmbree, kBackendOsmesa};

// A single upright wall facing +Z: x in [-half_width, half_width], y in
// [0, height], at z = -distance (straight ahead of an agent at the origin
// with yaw 0). No floor, no rooms.
Scene WallAhead(float distance, float height, float half_width);

// A thin upright pole (square section `side`) centred at (x, z), from the
// floor to `height`. No floor, no rooms.
Scene Pole(float x, float z, float side, float height);

// The golden room: 5 x 6 m, ceiling, planks floor, painted walls, a carpet
// box, a tiled box and a red cabinet; the agent stands at (2.5, 0, 5)
// looking north (yaw 0).
Scene GoldenRoom();

std::shared_ptr<const RenderScene> Share(Scene scene);

RenderConfig Config(const std::string& backend, int width, int height, double hfov_deg = 90.0);

struct Frame {
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
};
Frame RenderOne(Renderer* renderer, const Pose& pose);

// Mean absolute difference of two equal-sized byte images.
double MeanAbsDiff(std::span<const uint8_t> a, std::span<const uint8_t> b);

}  // namespace budvln::env::render_testing
