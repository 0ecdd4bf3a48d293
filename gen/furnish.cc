#include "gen/furnish.h"

#include <algorithm>
#include <array>

namespace budvln::env::gen {
namespace {

// Inset of the usable floor from a room's outline: half a wall plus a gap.
constexpr float kWallInset = kDefaultWallThickness / 2 + 0.01f;
// Two pieces closer than this are touching (m).
constexpr float kTouching = 0.02f;
// Door zones also reach this far past both jambs (m).
constexpr float kDoorSideMargin = 0.2f;
// Mounted pieces keep this far apart along a wall (m).
constexpr float kMountedGap = 0.3f;
// Floor pieces taller than this would hide a mounted piece (m).
constexpr float kMountedBottom = 1.1f;
constexpr int kPlacementTries = 40;
// Chairs around a dining table and at a desk: gap to the table (m).
constexpr float kChairTuck = 0.05f;

struct Rect {
  float x0, z0, x1, z1;
  bool Overlaps(const Rect& o, float gap = 0) const {
    return x0 < o.x1 + gap && o.x0 < x1 + gap && z0 < o.z1 + gap && o.z0 < z1 + gap;
  }
};

enum class Mode { kWall, kCorner, kCenter, kMounted };

struct Item {
  const char* anchor;
  Mode mode;
  double chance;
  int max_count = 1;
};

const std::vector<Item>& Recipe(RoomType type) {
  static const auto* recipes = new std::array<std::vector<Item>, kNumRoomTypes>{{
      // hallway
      {{"bench", Mode::kWall, 0.4},
       {"plant", Mode::kCorner, 0.7, 2},
       {"cabinet", Mode::kWall, 0.3},
       {"lamp", Mode::kCorner, 0.3},
       {"painting", Mode::kMounted, 0.7, 2}},
      // living room
      {{"sofa", Mode::kWall, 1.0},
       {"tv", Mode::kWall, 0.9},
       {"piano", Mode::kWall, 0.3},
       {"fireplace", Mode::kWall, 0.3},
       {"bookshelf", Mode::kWall, 0.5},
       {"armchair", Mode::kWall, 0.6},
       {"plant", Mode::kCorner, 0.8, 2},
       {"lamp", Mode::kCorner, 0.6},
       {"cabinet", Mode::kWall, 0.2},
       {"painting", Mode::kMounted, 0.8, 2}},
      // kitchen
      {{"counter", Mode::kWall, 1.0},
       {"fridge", Mode::kCorner, 1.0},
       {"stove", Mode::kWall, 0.9},
       {"sink", Mode::kWall, 0.8},
       {"dining_table", Mode::kCenter, 0.25},
       {"cabinet", Mode::kWall, 0.4},
       {"plant", Mode::kCorner, 0.3},
       {"painting", Mode::kMounted, 0.3}},
      // bedroom
      {{"bed", Mode::kWall, 1.0},
       {"wardrobe", Mode::kWall, 0.9},
       {"dresser", Mode::kWall, 0.5},
       {"desk", Mode::kWall, 0.25},
       {"armchair", Mode::kWall, 0.2},
       {"lamp", Mode::kCorner, 0.5},
       {"plant", Mode::kCorner, 0.4},
       {"painting", Mode::kMounted, 0.7},
       {"mirror", Mode::kMounted, 0.2}},
      // bathroom
      {{"bathtub", Mode::kCorner, 0.7},
       {"toilet", Mode::kWall, 1.0},
       {"sink", Mode::kWall, 1.0},
       {"washing_machine", Mode::kWall, 0.3},
       {"cabinet", Mode::kWall, 0.2},
       {"plant", Mode::kCorner, 0.3},
       {"mirror", Mode::kMounted, 0.6}},
      // dining room
      {{"dining_table", Mode::kCenter, 1.0},
       {"cabinet", Mode::kWall, 0.6},
       {"bookshelf", Mode::kWall, 0.2},
       {"piano", Mode::kWall, 0.15},
       {"plant", Mode::kCorner, 0.7},
       {"lamp", Mode::kCorner, 0.4},
       {"painting", Mode::kMounted, 0.7}},
      // office
      {{"desk", Mode::kWall, 1.0},
       {"bookshelf", Mode::kWall, 0.8},
       {"cabinet", Mode::kWall, 0.5},
       {"armchair", Mode::kWall, 0.3},
       {"piano", Mode::kWall, 0.1},
       {"plant", Mode::kCorner, 0.6},
       {"lamp", Mode::kCorner, 0.5},
       {"painting", Mode::kMounted, 0.6}},
  }};
  return (*recipes)[static_cast<int>(type)];
}

// (x, z) turned by r quarter turns; r = 0 keeps a piece's back toward -z.
std::array<float, 2> Turn(int r, float x, float z) {
  switch (r & 3) {
    case 0:
      return {x, z};
    case 1:
      return {-z, x};
    case 2:
      return {-x, -z};
    default:
      return {z, -x};
  }
}

struct Member {
  FurnitureModel model;
  int turn = 0;          // relative to the group
  float ox = 0, oz = 0;  // origin in the group frame
};

// A group of pieces placed as one unit, in a frame like a single piece's.
struct Group {
  std::vector<Member> members;
  Rect footprint{};  // in the group frame
  float height = 0;
};

// World parts of a member placed with group turn `r` and origin (gx, gz).
std::vector<Part> WorldParts(const Member& m, int r, float gx, float gz) {
  std::vector<Part> out;
  for (Part p : m.model.parts) {
    const auto a = Turn(m.turn, p.box.min[0], p.box.min[2]);
    const auto b = Turn(m.turn, p.box.max[0], p.box.max[2]);
    const auto wa = Turn(r, a[0] + m.ox, a[1] + m.oz);
    const auto wb = Turn(r, b[0] + m.ox, b[1] + m.oz);
    p.box.min = {std::min(wa[0], wb[0]) + gx, p.box.min[1], std::min(wa[1], wb[1]) + gz};
    p.box.max = {std::max(wa[0], wb[0]) + gx, p.box.max[1], std::max(wa[1], wb[1]) + gz};
    out.push_back(p);
  }
  return out;
}

Rect Footprint(const std::vector<Part>& parts) {
  Rect r{parts[0].box.min[0], parts[0].box.min[2], parts[0].box.max[0], parts[0].box.max[2]};
  for (const Part& p : parts) {
    r.x0 = std::min(r.x0, p.box.min[0]);
    r.z0 = std::min(r.z0, p.box.min[2]);
    r.x1 = std::max(r.x1, p.box.max[0]);
    r.z1 = std::max(r.z1, p.box.max[2]);
  }
  return r;
}

Group MakeGroup(const std::string& anchor, Rng* rng) {
  Group g;
  Member main{BuildFurniture(anchor, rng)};
  const float w = main.model.width, d = main.model.depth;
  g.members.push_back(main);
  if (anchor == "bed") {
    for (float side : {-1.f, 1.f}) {
      if (!rng->Bernoulli(0.75)) continue;
      Member n{BuildFurniture("nightstand", rng)};
      n.ox = side * (w / 2 + kTouching + n.model.width / 2);
      g.members.push_back(n);
    }
  } else if (anchor == "dining_table") {
    const int per_side = w > 1.6f ? 2 : 1;
    const std::string chair_seed = "chair";
    Member proto{BuildFurniture(chair_seed, rng)};  // one colour for the set
    for (int s = 0; s < 2; ++s) {
      for (int i = 0; i < per_side; ++i) {
        Member c = proto;
        c.ox = per_side == 1 ? 0.f : (i == 0 ? -w / 4 : w / 4);
        if (s == 0) {
          c.turn = 2;  // in front, facing the table
          c.oz = d + kChairTuck + c.model.depth;
        } else {
          c.oz = -kChairTuck - c.model.depth;
        }
        g.members.push_back(c);
      }
    }
  } else if (anchor == "desk") {
    Member c{BuildFurniture("chair", rng)};
    c.turn = 2;
    c.oz = d + kChairTuck + c.model.depth;
    g.members.push_back(c);
  } else if (anchor == "sofa" && rng->Bernoulli(0.7)) {
    Member t{BuildFurniture("coffee_table", rng)};
    t.oz = d + 0.45f;
    g.members.push_back(t);
  }
  std::vector<Part> all;
  for (const Member& m : g.members) {
    for (const Part& p : WorldParts(m, 0, 0, 0)) {
      all.push_back(p);
      g.height = std::max(g.height, p.box.max[1]);
    }
  }
  g.footprint = Footprint(all);
  return g;
}

struct RoomState {
  Rect interior;
  std::vector<Rect> doors;    // zones kept free
  std::vector<Rect> floor;    // footprints of placed groups
  std::vector<Rect> tall;     // footprints of groups that hide mounted pieces
  std::vector<Rect> mounted;  // footprints of mounted pieces
};

std::vector<Rect> DoorZones(const RoomSpec& spec) {
  std::vector<Rect> zones;
  for (const DoorSpec& d : spec.doors) {
    const float a = d.center - d.width / 2 - kDoorSideMargin;
    const float b = d.center + d.width / 2 + kDoorSideMargin;
    switch (d.side) {
      case Side::kNorth:
        zones.push_back({a, spec.z0, b, spec.z0 + kDoorClearance});
        break;
      case Side::kSouth:
        zones.push_back({a, spec.z1 - kDoorClearance, b, spec.z1});
        break;
      case Side::kWest:
        zones.push_back({spec.x0, a, spec.x0 + kDoorClearance, b});
        break;
      case Side::kEast:
        zones.push_back({spec.x1 - kDoorClearance, a, spec.x1, b});
        break;
    }
  }
  return zones;
}

// Each edge of `r` either touches the wall or leaves kMinClearance to it.
bool WallGapsOk(const Rect& r, const Rect& in) {
  for (float gap : {r.x0 - in.x0, in.x1 - r.x1, r.z0 - in.z0, in.z1 - r.z1}) {
    if (gap < -kTouching) return false;
    if (gap > kTouching && gap < kMinClearance) return false;
  }
  return true;
}

// Tries to place group g; returns the group turn and origin on success.
bool TryPlace(const Group& g, Mode mode, RoomState* st, Rng* rng, int* turn, float* gx, float* gz) {
  const Rect& in = st->interior;
  for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
    const int r = static_cast<int>(rng->UniformInt(4));
    // Footprint of the group turned by r, with its origin at (0, 0).
    const auto a = Turn(r, g.footprint.x0, g.footprint.z0);
    const auto b = Turn(r, g.footprint.x1, g.footprint.z1);
    const Rect f0{std::min(a[0], b[0]), std::min(a[1], b[1]), std::max(a[0], b[0]),
                  std::max(a[1], b[1])};
    float dx = 0, dz = 0;
    const bool along_x = (r & 1) == 0;  // the back lies along an x-parallel wall
    const float lo_along = along_x ? in.x0 - f0.x0 : in.z0 - f0.z0;
    const float hi_along = along_x ? in.x1 - f0.x1 : in.z1 - f0.z1;
    if (hi_along < lo_along) continue;
    float along = static_cast<float>(rng->Uniform(lo_along, hi_along));
    if (mode == Mode::kCorner) along = rng->Bernoulli(0.5) ? lo_along : hi_along;
    if (mode == Mode::kCenter) {
      const float mx0 = in.x0 + kMinClearance - f0.x0, mx1 = in.x1 - kMinClearance - f0.x1;
      const float mz0 = in.z0 + kMinClearance - f0.z0, mz1 = in.z1 - kMinClearance - f0.z1;
      if (mx1 < mx0 || mz1 < mz0) return false;
      dx = static_cast<float>(rng->Uniform(mx0, mx1));
      dz = static_cast<float>(rng->Uniform(mz0, mz1));
    } else {
      // The back touches the wall the turn faces away from.
      const float back = r == 0   ? in.z0 - f0.z0
                         : r == 1 ? in.x1 - f0.x1
                         : r == 2 ? in.z1 - f0.z1
                                  : in.x0 - f0.x0;
      if (along_x) {
        dx = along, dz = back;
      } else {
        dx = back, dz = along;
      }
    }
    const Rect f{f0.x0 + dx, f0.z0 + dz, f0.x1 + dx, f0.z1 + dz};
    bool ok = true;
    for (const Rect& d : st->doors) ok = ok && !f.Overlaps(d);
    if (mode == Mode::kMounted) {
      for (const Rect& m : st->mounted) ok = ok && !f.Overlaps(m, kMountedGap);
      for (const Rect& t : st->tall) ok = ok && !f.Overlaps(t);
    } else {
      ok = ok && WallGapsOk(f, in);
      for (const Rect& p : st->floor) ok = ok && !f.Overlaps(p, kMinClearance);
      for (const Rect& m : st->mounted) {
        ok = ok && !(g.height > kMountedBottom && f.Overlaps(m));
      }
    }
    if (!ok) continue;
    if (mode == Mode::kMounted) {
      st->mounted.push_back(f);
    } else {
      st->floor.push_back(f);
      if (g.height > kMountedBottom) st->tall.push_back(f);
    }
    *turn = r, *gx = dx, *gz = dz;
    return true;
  }
  return false;
}

}  // namespace

std::vector<PlacedObject> Furnish(const HouseLayout& layout, Rng* rng) {
  std::vector<PlacedObject> out;
  for (size_t ri = 0; ri < layout.rooms.size(); ++ri) {
    const RoomSpec& spec = layout.rooms[ri];
    RoomState st;
    st.interior = {spec.x0 + kWallInset, spec.z0 + kWallInset, spec.x1 - kWallInset,
                   spec.z1 - kWallInset};
    st.doors = DoorZones(spec);
    for (const Item& item : Recipe(layout.types[ri])) {
      for (int c = 0; c < item.max_count; ++c) {
        if (!rng->Bernoulli(item.chance)) continue;
        const Group g = MakeGroup(item.anchor, rng);
        int turn = 0;
        float gx = 0, gz = 0;
        if (!TryPlace(g, item.mode, &st, rng, &turn, &gx, &gz)) continue;
        for (const Member& m : g.members) {
          PlacedObject o;
          o.category = m.model.category;
          o.color = m.model.color;
          o.room = static_cast<int32_t>(ri);
          o.parts = WorldParts(m, turn, gx, gz);
          o.bbox = o.parts[0].box;
          for (const Part& p : o.parts) {
            for (int k = 0; k < 3; ++k) {
              o.bbox.min[k] = std::min(o.bbox.min[k], p.box.min[k]);
              o.bbox.max[k] = std::max(o.bbox.max[k], p.box.max[k]);
            }
          }
          out.push_back(std::move(o));
        }
      }
    }
  }
  return out;
}

}  // namespace budvln::env::gen
