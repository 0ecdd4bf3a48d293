#include "env/render/demo_house.h"

#include <array>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "env/scene_builder.h"

namespace budvln::env {

namespace {

constexpr float kDoorWidth = 1.f;
constexpr int kMaxRoomsPerSide = 64;
constexpr int kMaxPieces = 200;
// Furniture stays this far from the walls (m), so doors stay clear.
constexpr float kFurnitureMargin = 0.5f;
constexpr float kMinPiece = 0.4f;
constexpr float kMaxPiece = 1.2f;
constexpr float kTableHeight = 0.75f;
constexpr float kTableTop = 0.05f;
constexpr float kLeg = 0.06f;
constexpr float kCabinetMin = 0.8f;
constexpr float kCabinetMax = 1.9f;
constexpr float kSofaSeat = 0.45f;
constexpr float kSofaBack = 0.9f;
constexpr float kSofaBackDepth = 0.2f;

struct Palette {
  std::array<uint8_t, 3> rgb;
  const char* name;
};
constexpr Palette kWallColours[] = {{{225, 220, 205}, "cream"},
                                    {{170, 200, 225}, "blue"},
                                    {{200, 225, 180}, "green"},
                                    {{235, 200, 190}, "pink"},
                                    {{215, 215, 215}, "grey"}};
constexpr Palette kFloorColours[] = {
    {{165, 120, 80}, "oak"}, {{200, 200, 195}, "stone"}, {{120, 60, 60}, "wine"}};
constexpr Texture kFloorTextures[] = {Texture::kPlanks, Texture::kTiles, Texture::kCarpet};
constexpr Palette kFurnitureColours[] = {{{180, 40, 40}, "red"},    {{40, 70, 160}, "blue"},
                                         {{60, 140, 60}, "green"},  {{220, 190, 60}, "yellow"},
                                         {{90, 60, 40}, "brown"},   {{30, 30, 30}, "black"},
                                         {{235, 235, 235}, "white"}};
constexpr const char* kRoomTypes[] = {"living_room", "kitchen", "bedroom", "bathroom", "office"};

template <typename T, size_t N>
constexpr size_t Count(const T (&)[N]) {
  return N;
}

float Uniform(Rng* rng, float lo, float hi) { return static_cast<float>(rng->Uniform(lo, hi)); }

// One piece of furniture with its footprint [x0, x0 + sx] x [z0, z0 + sz].
void AddPiece(SceneBuilder* b, Rng* rng, int32_t room, float x0, float z0, float sx, float sz,
              float floor_y) {
  const size_t c = rng->UniformInt(Count(kFurnitureColours));
  const Palette& p = kFurnitureColours[c];
  const uint16_t m = b->AddMaterial(std::string("furniture_") + p.name, p.rgb, Texture::kPlain);
  const float x1 = x0 + sx;
  const float z1 = z0 + sz;
  const float y = floor_y;
  switch (rng->UniformInt(3)) {
    case 0: {  // table: a top on four legs
      const int32_t id = b->AddObject(
          "table", p.name, {{x0, y + kTableHeight - kTableTop, z0}, {x1, y + kTableHeight, z1}}, m,
          room);
      const float lx[2] = {x0, x1 - kLeg};
      const float lz[2] = {z0, z1 - kLeg};
      for (float ax : lx) {
        for (float az : lz) {
          b->AddBox({{ax, y, az}, {ax + kLeg, y + kTableHeight - kTableTop, az + kLeg}}, m, id);
        }
      }
      break;
    }
    case 1:  // cabinet
      b->AddObject("cabinet", p.name,
                   {{x0, y, z0}, {x1, y + Uniform(rng, kCabinetMin, kCabinetMax), z1}}, m, room);
      break;
    default: {  // sofa: seat and back
      const int32_t id =
          b->AddObject("sofa", p.name, {{x0, y, z0}, {x1, y + kSofaSeat, z1}}, m, room);
      b->AddBox({{x0, y, z1 - kSofaBackDepth}, {x1, y + kSofaBack, z1}}, m, id);
      break;
    }
  }
}

}  // namespace

Scene DemoHouse(const DemoHouseSpec& spec) {
  if (spec.rows < 1 || spec.cols < 1 || spec.rows > kMaxRoomsPerSide ||
      spec.cols > kMaxRoomsPerSide) {
    Fail("DemoHouse: rows and cols must be in 1..{}, got {}x{}", kMaxRoomsPerSide, spec.rows,
         spec.cols);
  }
  if (!(spec.room_size > 2 * kFurnitureMargin + kMaxPiece)) {
    Fail("DemoHouse: room_size {} is too small (more than {} m needed)", spec.room_size,
         2 * kFurnitureMargin + kMaxPiece);
  }
  if (spec.pieces_per_room < 0 || spec.pieces_per_room > kMaxPieces) {
    Fail("DemoHouse: pieces_per_room must be in 0..{}, got {}", kMaxPieces, spec.pieces_per_room);
  }
  SceneBuilder b("demo/house_" + std::to_string(spec.rows) + "x" + std::to_string(spec.cols));
  const uint16_t ceiling = b.AddMaterial("ceiling", {240, 240, 235}, Texture::kPaint);
  Rng rng = Rng::Stream(spec.seed, "demo_house");
  const float s = spec.room_size;
  const auto index = [&](int r, int c) { return r * spec.cols + c; };
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) {
      const int i = index(r, c);
      const Palette& wall = kWallColours[static_cast<size_t>(i) % Count(kWallColours)];
      const size_t f = static_cast<size_t>(i) % Count(kFloorColours);
      RoomSpec room;
      room.type = kRoomTypes[static_cast<size_t>(i) % Count(kRoomTypes)];
      room.x0 = c * s;
      room.x1 = (c + 1) * s;
      room.z0 = r * s;
      room.z1 = (r + 1) * s;
      room.wall_material =
          b.AddMaterial(std::string("wall_") + wall.name, wall.rgb, Texture::kPaint);
      room.floor_material = b.AddMaterial(std::string("floor_") + kFloorColours[f].name,
                                          kFloorColours[f].rgb, kFloorTextures[f]);
      room.ceiling = true;
      room.ceiling_material = ceiling;
      // Shared walls are built by the room to their north / west.
      room.walls[static_cast<int>(Side::kNorth)] = r == 0;
      room.walls[static_cast<int>(Side::kWest)] = c == 0;
      const float mid_x = (c + 0.5f) * s;
      const float mid_z = (r + 0.5f) * s;
      if (c + 1 < spec.cols)
        room.doors.push_back({Side::kEast, mid_z, kDoorWidth, kDefaultDoorHeight, index(r, c + 1)});
      if (c > 0)
        room.doors.push_back({Side::kWest, mid_z, kDoorWidth, kDefaultDoorHeight, index(r, c - 1)});
      if (r + 1 < spec.rows)
        room.doors.push_back(
            {Side::kSouth, mid_x, kDoorWidth, kDefaultDoorHeight, index(r + 1, c)});
      if (r > 0)
        room.doors.push_back(
            {Side::kNorth, mid_x, kDoorWidth, kDefaultDoorHeight, index(r - 1, c)});
      const int32_t id = b.AddRoom(room);
      for (int k = 0; k < spec.pieces_per_room; ++k) {
        const float sx = Uniform(&rng, kMinPiece, kMaxPiece);
        const float sz = Uniform(&rng, kMinPiece, kMaxPiece);
        const float x0 = Uniform(&rng, room.x0 + kFurnitureMargin, room.x1 - kFurnitureMargin - sx);
        const float z0 = Uniform(&rng, room.z0 + kFurnitureMargin, room.z1 - kFurnitureMargin - sz);
        AddPiece(&b, &rng, id, x0, z0, sx, sz, room.floor_y);
      }
    }
  }
  return b.Build();
}

}  // namespace budvln::env
