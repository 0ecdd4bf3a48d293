#include "gen/house_layout.h"

#include <algorithm>
#include <array>

#include "core/error.h"

namespace budvln::env::gen {
namespace {

struct Range {
  float lo, hi;
  float Draw(Rng* rng) const { return static_cast<float>(rng->Uniform(lo, hi)); }
};

// Width (along the hallway) and depth (away from it) of each room type (m).
struct RoomSize {
  Range width, depth;
};
constexpr std::array<RoomSize, kNumRoomTypes> kRoomSizes{{
    {{0, 0}, {0, 0}},          // hallway: sized from the rooms
    {{4.5, 6.5}, {4.0, 5.5}},  // living room
    {{3.0, 4.5}, {3.2, 4.5}},  // kitchen
    {{3.2, 4.5}, {3.5, 4.8}},  // bedroom
    {{2.3, 3.0}, {2.6, 3.2}},  // bathroom
    {{3.5, 4.5}, {3.5, 4.5}},  // dining room
    {{3.0, 4.0}, {3.0, 4.2}},  // office
}};
constexpr Range kHallwayWidth{1.5f, 2.0f};
constexpr Range kDoorWidth{0.9f, 1.1f};
constexpr Range kOpenDoorWidth{1.4f, 2.0f};  // the living room's wide opening
// Keeps a door this far from the corners of its wall (m, beyond its half width).
constexpr float kDoorCornerMargin = 0.35f;
// Chance that two neighbouring rooms are joined by an inner door.
constexpr double kInnerDoorChance = 0.3;
constexpr double kPairedDoorChance = 0.8;  // kitchen-dining, living-dining, bedroom-bathroom

const std::array<std::string, kNumRoomTypes> kTypeIds{
    "hallway", "living_room", "kitchen", "bedroom", "bathroom", "dining_room", "office"};

bool Paired(RoomType a, RoomType b) {
  auto is = [&](RoomType x, RoomType y) { return (a == x && b == y) || (a == y && b == x); };
  return is(RoomType::kKitchen, RoomType::kDiningRoom) ||
         is(RoomType::kLivingRoom, RoomType::kDiningRoom) ||
         is(RoomType::kBedroom, RoomType::kBathroom);
}

// The side room types of a house with n side rooms: the four every house
// has first (as far as n allows), then a shuffled mix of the others.
std::vector<RoomType> DrawTypes(int n, Rng* rng) {
  std::vector<RoomType> types{RoomType::kLivingRoom, RoomType::kKitchen, RoomType::kBedroom,
                              RoomType::kBathroom};
  std::vector<RoomType> extras{RoomType::kDiningRoom, RoomType::kOffice,     RoomType::kBedroom,
                               RoomType::kBathroom,   RoomType::kDiningRoom, RoomType::kOffice,
                               RoomType::kBedroom};
  rng->Shuffle(extras.begin(), extras.end());
  types.resize(std::min<size_t>(types.size(), n));
  for (size_t i = 0; static_cast<int>(types.size()) < n; ++i) {
    types.push_back(extras[i % extras.size()]);
  }
  rng->Shuffle(types.begin(), types.end());
  return types;
}

DoorSpec Door(Side side, float center, float width, int32_t to_room) {
  DoorSpec d;
  d.side = side;
  d.center = center;
  d.width = width;
  d.to_room = to_room;
  return d;
}

}  // namespace

const std::string& RoomTypeId(RoomType type) { return kTypeIds[static_cast<int>(type)]; }

std::string RoomTypeWords(RoomType type) {
  std::string s = RoomTypeId(type);
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

HouseLayout MakeLayout(int num_rooms, Rng* rng) {
  if (num_rooms < 2) Fail("gen.min_rooms: a house needs at least 2 rooms, got {}", num_rooms);
  const int n = num_rooms - 1;
  const std::vector<RoomType> side_types = DrawTypes(n, rng);
  const int north = (n + static_cast<int>(rng->UniformInt(2))) / 2;
  // Rooms [0, north) of side_types are north of the hallway, the rest south.
  std::vector<float> width(n), depth(n);
  float sum[2] = {0, 0};
  for (int i = 0; i < n; ++i) {
    const RoomSize& size = kRoomSizes[static_cast<int>(side_types[i])];
    width[i] = size.width.Draw(rng);
    depth[i] = size.depth.Draw(rng);
    sum[i < north ? 0 : 1] += width[i];
  }
  const float length = std::max(sum[0], sum[1]);
  for (int i = 0; i < n; ++i) {
    const float s = sum[i < north ? 0 : 1];
    if (s > 0) width[i] *= length / s;
  }
  const float hall_w = kHallwayWidth.Draw(rng);

  HouseLayout layout;
  layout.types.push_back(RoomType::kHallway);
  RoomSpec hall;
  hall.type = RoomTypeId(RoomType::kHallway);
  hall.x0 = 0;
  hall.x1 = length;
  hall.z0 = 0;
  hall.z1 = hall_w;
  hall.ceiling = true;
  hall.walls = {false, true, false, true};  // north and south walls belong to the rooms
  layout.rooms.push_back(hall);

  float x[2] = {0, 0};
  for (int i = 0; i < n; ++i) {
    const bool is_north = i < north;
    const int s = is_north ? 0 : 1;
    RoomSpec r;
    r.type = RoomTypeId(side_types[i]);
    r.x0 = x[s];
    r.x1 = (i == north - 1 || i == n - 1) ? length : x[s] + width[i];
    x[s] = r.x1;
    if (is_north) {
      r.z0 = -depth[i];
      r.z1 = 0;
    } else {
      r.z0 = hall_w;
      r.z1 = hall_w + depth[i];
    }
    r.ceiling = true;
    layout.types.push_back(side_types[i]);
    layout.rooms.push_back(r);
  }

  // Doors onto the hallway.
  for (int i = 1; i <= n; ++i) {
    RoomSpec& r = layout.rooms[i];
    const bool is_north = i <= north;
    const float w =
        (layout.types[i] == RoomType::kLivingRoom ? kOpenDoorWidth : kDoorWidth).Draw(rng);
    const float margin = w / 2 + kDoorCornerMargin;
    const float cx = static_cast<float>(rng->Uniform(r.x0 + margin, r.x1 - margin));
    r.doors.push_back(Door(is_north ? Side::kSouth : Side::kNorth, cx, w, 0));
    layout.rooms[0].doors.push_back(Door(is_north ? Side::kNorth : Side::kSouth, cx, w, i));
  }

  // Walls between neighbours (the deeper room builds it) and inner doors.
  for (int i = 1; i <= n; ++i) {
    const bool is_north = i <= north;
    const bool first = i == 1 || i == north + 1;
    const bool last = i == north || i == n;
    RoomSpec& r = layout.rooms[i];
    if (first) r.walls[static_cast<int>(Side::kWest)] = true;
    if (last) {
      r.walls[static_cast<int>(Side::kEast)] = true;
      continue;
    }
    RoomSpec& next = layout.rooms[i + 1];
    const float d0 = r.z1 - r.z0, d1 = next.z1 - next.z0;
    const bool left_builds = d0 >= d1;
    r.walls[static_cast<int>(Side::kEast)] = left_builds;
    next.walls[static_cast<int>(Side::kWest)] = !left_builds;
    const double chance =
        Paired(layout.types[i], layout.types[i + 1]) ? kPairedDoorChance : kInnerDoorChance;
    if (!rng->Bernoulli(chance)) continue;
    // The door goes in the middle third of the overlapping part of the wall.
    const float w = kDoorWidth.Draw(rng);
    const float overlap = std::min(d0, d1);
    const float near = is_north ? 0.f : layout.rooms[0].z1;
    const float dir = is_north ? -1.f : 1.f;
    const float lo = overlap / 3, hi = 2 * overlap / 3;
    if (hi - lo < 0 || overlap < w + 2 * kDoorCornerMargin) continue;
    const float cz = near + dir * static_cast<float>(rng->Uniform(lo, hi));
    r.doors.push_back(Door(Side::kEast, cz, w, i + 1));
    next.doors.push_back(Door(Side::kWest, cz, w, i));
  }
  return layout;
}

}  // namespace budvln::env::gen
