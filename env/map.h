// Top-down maps of a scene (OpenCV PNG): navmesh, rooms, objects, an
// episode's start, goal and success radius, its reference path and an agent
// path. North (-Z) is up, +X to the right.
//
// Thread safety: reentrant. Errors: budvln::Error naming the output file when
// it cannot be written; invalid options are Errors naming the option.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/records.h"
#include "env/navmesh.h"
#include "env/scene.h"

namespace budvln::env {

struct MapOptions {
  double pixels_per_metre = 40.0;
  int margin_px = 20;
  double success_radius_m = 3.0;  // drawn around the goal
};

struct MapLayers {
  const Scene* scene = nullptr;      // required
  const NavMesh* navmesh = nullptr;  // optional
  std::optional<Vec3d> start, goal;
  std::vector<Vec3d> reference_path;  // drawn in blue
  std::vector<Vec3d> agent_path;      // drawn in red
};

// Draws the map and writes it as PNG to `path`. Returns {width, height}.
std::array<int, 2> DrawTopDownMap(const MapLayers& layers, const MapOptions& options,
                                  const std::string& path);

}  // namespace budvln::env
