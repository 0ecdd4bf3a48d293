// Furnishing: places the pieces of furniture.h in the rooms of a layout, by
// per-room-type recipes (a bedroom gets a bed with night stands, a wardrobe,
// maybe a desk; a dining room a table with chairs; ...).
//
// Placement keeps the free space in one piece: nothing stands in front of a
// door, pieces are flush with a wall or at least kMinClearance from walls,
// and two groups are either kMinClearance apart or not placed. Pockets can
// still arise in rare arrangements; the house generator verifies the navmesh
// and redraws the house when one does (house.h).
//
// Thread safety: pure functions of their arguments.
#pragma once

#include <string>
#include <vector>

#include "core/rng.h"
#include "gen/furniture.h"
#include "gen/house_layout.h"

namespace budvln::env::gen {

// Free floor kept between groups of furniture and between a group and a wall
// it does not touch (m): wide enough for the agent (radius 0.1 m) to pass.
inline constexpr float kMinClearance = 0.55f;
// Depth of the floor kept free in front of each door, on both sides (m).
inline constexpr float kDoorClearance = 1.0f;

// A piece placed in the world: its parts in world coordinates.
struct PlacedObject {
  std::string category;
  std::string color;
  int32_t room = -1;
  std::vector<Part> parts;  // boxes in world coordinates
  Aabb bbox;                // union of the parts
};

// Furnishes every room of `layout`. The hallway gets only a few landmarks
// along its walls.
std::vector<PlacedObject> Furnish(const HouseLayout& layout, Rng* rng);

}  // namespace budvln::env::gen
