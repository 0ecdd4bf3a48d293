// Hand-built scenes with known geometry, for tests with analytic answers,
// benchmarks and examples. Each is made with SceneBuilder; free space (the
// space inside the walls) is given exactly, so the navmesh is that space
// eroded by the agent radius.
//
// Thread safety: pure functions. Errors: invalid sizes throw budvln::Error.
#pragma once

#include "env/scene.h"

namespace budvln::env {

// Wall thickness of the sample scenes and their wall height (m).
inline constexpr float kSampleWallThickness = 0.2f;
inline constexpr float kSampleWallHeight = 2.5f;

// A straight corridor: free space [0, length] x [0, width] (x, z), floor at y=0.
Scene StraightCorridor(float length, float width);

// An L-shaped corridor: free space [0, arm] x [0, width] (along +x) joined
// with [arm - width, arm] x [0, arm] (along +z). The inner corner of the free
// space is (arm - width, width).
Scene LCorridor(float arm, float width);

// Two square rooms [0, size] x [0, size] and [size, 2 size] x [0, size]
// sharing the wall at x = size, with a door of `door_width` centred at
// z = size / 2 (no door when door_width is 0: two closed rooms).
Scene TwoRooms(float size, float door_width);

// rows x cols square rooms of side `size` starting at the origin, each
// connected to its east and south neighbours by a 1 m door, with one box of
// furniture in every room. RoomGrid(2, 5, 4) is the 10-room benchmark scene.
Scene RoomGrid(int rows, int cols, float size);

}  // namespace budvln::env
