// The floor plan of a generated house: a hallway (room 0) running along +x
// with typed rooms on both sides, every room opening onto the hallway and
// some neighbours joined by inner doors.
//
//          z = -depth  +--------+------+-----------+
//                      | kitchen| bath | bedroom   |    north rooms
//          z = 0       +--D-----+--D---+-----D-----+
//                      |  hallway (room 0)         |
//          z = width   +----D------+------D--------+
//                      | living    | office        |    south rooms
//                      +-----------+---------------+
//
// Shared walls are built once (RoomSpec::walls): a side room builds its wall
// toward the hallway, and of two neighbours the deeper one builds the wall
// between them, so every wall segment exists exactly once.
//
// Thread safety: pure functions of their arguments.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "env/scene_builder.h"

namespace budvln::env::gen {

enum class RoomType : uint8_t {
  kHallway = 0,
  kLivingRoom,
  kKitchen,
  kBedroom,
  kBathroom,
  kDiningRoom,
  kOffice,
};
inline constexpr int kNumRoomTypes = 7;

// "hallway", "living_room", ... (the Room::type written into scenes).
const std::string& RoomTypeId(RoomType type);
// "hallway", "living room", ... (the words used in instructions).
std::string RoomTypeWords(RoomType type);

struct HouseLayout {
  // Room specs ready for SceneBuilder::AddRoom except for their materials.
  std::vector<RoomSpec> rooms;
  std::vector<RoomType> types;  // one per room
};

// A random layout of `num_rooms` rooms (>= 2; the hallway is one of them).
HouseLayout MakeLayout(int num_rooms, Rng* rng);

}  // namespace budvln::env::gen
