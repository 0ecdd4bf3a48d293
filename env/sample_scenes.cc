#include "env/sample_scenes.h"

#include <string>

#include "core/error.h"
#include "env/scene_builder.h"

namespace budvln::env {
namespace {

constexpr std::array<uint8_t, 3> kFloorRgb{170, 140, 100};
constexpr std::array<uint8_t, 3> kWallRgb{225, 225, 215};
constexpr std::array<uint8_t, 3> kFurnitureRgb{180, 40, 40};
constexpr float kDoorWidth = 1.0f;
// Furniture of RoomGrid: a box this far from the room's north-west corner.
constexpr float kFurnitureInset = 0.4f;
constexpr float kFurnitureSize = 0.8f;
constexpr float kFurnitureHeight = 0.6f;

struct Materials {
  uint16_t floor, wall, furniture;
};

Materials AddSampleMaterials(SceneBuilder* b) {
  return {b->AddMaterial("floor", kFloorRgb, Texture::kPlanks),
          b->AddMaterial("wall", kWallRgb, Texture::kPaint),
          b->AddMaterial("furniture", kFurnitureRgb, Texture::kPlain)};
}

// A wall box covering [x0, x1] x [z0, z1] from the floor up.
void Block(SceneBuilder* b, uint16_t material, float x0, float z0, float x1, float z1) {
  b->AddBox({{x0, 0.f, z0}, {x1, kSampleWallHeight, z1}}, material);
}

}  // namespace

Scene StraightCorridor(float length, float width) {
  if (!(length > 0) || !(width > 0)) Fail("StraightCorridor: sizes must be positive");
  SceneBuilder b("sample/straight_corridor");
  const Materials m = AddSampleMaterials(&b);
  const float t = kSampleWallThickness;
  b.AddFloor(0, 0, length, width, 0, m.floor);
  Block(&b, m.wall, -t, -t, length + t, 0);             // north
  Block(&b, m.wall, -t, width, length + t, width + t);  // south
  Block(&b, m.wall, -t, 0, 0, width);                   // west
  Block(&b, m.wall, length, 0, length + t, width);      // east
  return b.Build();
}

Scene LCorridor(float arm, float width) {
  if (!(width > 0) || !(arm > width)) Fail("LCorridor: need 0 < width < arm");
  SceneBuilder b("sample/l_corridor");
  const Materials m = AddSampleMaterials(&b);
  const float t = kSampleWallThickness;
  const float inner_x = arm - width;
  b.AddFloor(0, 0, arm, width, 0, m.floor);
  b.AddFloor(inner_x, width, arm, arm, 0, m.floor);
  Block(&b, m.wall, -t, -t, arm + t, 0);                  // outer north
  Block(&b, m.wall, -t, 0, 0, width);                     // west end
  Block(&b, m.wall, arm, 0, arm + t, arm);                // outer east
  Block(&b, m.wall, inner_x - t, arm, arm + t, arm + t);  // south end
  Block(&b, m.wall, -t, width, inner_x, width + t);       // inner, along x
  Block(&b, m.wall, inner_x - t, width, inner_x, arm);    // inner, along z
  return b.Build();
}

Scene TwoRooms(float size, float door_width) {
  if (!(size > 0) || door_width < 0) Fail("TwoRooms: need size > 0 and door_width >= 0");
  SceneBuilder b(door_width > 0 ? "sample/two_rooms" : "sample/two_closed_rooms");
  const Materials m = AddSampleMaterials(&b);
  RoomSpec west;
  west.type = "living_room";
  west.x0 = 0;
  west.z0 = 0;
  west.x1 = size;
  west.z1 = size;
  west.floor_material = m.floor;
  west.wall_material = m.wall;
  west.wall_thickness = kSampleWallThickness;
  RoomSpec east = west;
  east.type = "kitchen";
  east.x0 = size;
  east.x1 = 2 * size;
  east.walls[static_cast<int>(Side::kWest)] = false;  // the shared wall is west's
  if (door_width > 0) {
    west.doors.push_back({Side::kEast, size / 2, door_width, kDefaultDoorHeight, 1});
    east.doors.push_back({Side::kWest, size / 2, door_width, kDefaultDoorHeight, 0});
  }
  b.AddRoom(west);
  b.AddRoom(east);
  return b.Build();
}

Scene RoomGrid(int rows, int cols, float size) {
  if (rows < 1 || cols < 1 || !(size > 2 * kDoorWidth)) {
    Fail("RoomGrid: need rows, cols >= 1 and size > {}", 2 * kDoorWidth);
  }
  SceneBuilder b("sample/room_grid_" + std::to_string(rows) + "x" + std::to_string(cols));
  const Materials m = AddSampleMaterials(&b);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int index = r * cols + c;
      RoomSpec s;
      s.type = "room_" + std::to_string(index);
      s.x0 = c * size;
      s.x1 = (c + 1) * size;
      s.z0 = r * size;
      s.z1 = (r + 1) * size;
      s.floor_material = m.floor;
      s.wall_material = m.wall;
      s.wall_thickness = kSampleWallThickness;
      // Each shared wall is built once, by the room west or north of it.
      s.walls[static_cast<int>(Side::kNorth)] = r == 0;
      s.walls[static_cast<int>(Side::kWest)] = c == 0;
      const float cx = s.x0 + size / 2, cz = s.z0 + size / 2;
      if (c + 1 < cols)
        s.doors.push_back({Side::kEast, cz, kDoorWidth, kDefaultDoorHeight, index + 1});
      if (c > 0) s.doors.push_back({Side::kWest, cz, kDoorWidth, kDefaultDoorHeight, index - 1});
      if (r + 1 < rows) {
        s.doors.push_back({Side::kSouth, cx, kDoorWidth, kDefaultDoorHeight, index + cols});
      }
      if (r > 0)
        s.doors.push_back({Side::kNorth, cx, kDoorWidth, kDefaultDoorHeight, index - cols});
      const int32_t room = b.AddRoom(s);
      const float fx = s.x0 + kFurnitureInset, fz = s.z0 + kFurnitureInset;
      b.AddObject("table", "red",
                  {{fx, 0.f, fz}, {fx + kFurnitureSize, kFurnitureHeight, fz + kFurnitureSize}},
                  m.furniture, room);
    }
  }
  return b.Build();
}

}  // namespace budvln::env
