// DemoHouse: a furnished grid of rooms with every texture the renderer
// knows, for the renderer's tests, its benchmarks and `budvln render
// --scene demo`. Rooms are rows x cols squares with ceilings, doors to their
// east and south neighbours, and `pieces_per_room` pieces of furniture (tables
// on legs, cabinets, sofas) placed from a seeded Rng, so the scene is the
// same on every run. DemoHouse({}) has 10 rooms and about 6k triangles.
//
// Thread safety: a pure function. Errors: invalid sizes throw budvln::Error.
#pragma once

#include <cstdint>

#include "env/scene.h"

namespace budvln::env {

struct DemoHouseSpec {
  int rows = 2;
  int cols = 5;
  float room_size = 4.f;  // metres
  int pieces_per_room = 18;
  uint64_t seed = 1;
};

Scene DemoHouse(const DemoHouseSpec& spec);

}  // namespace budvln::env
