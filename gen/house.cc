#include "gen/house.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/rng.h"
#include "env/nav_query.h"
#include "env/scene_builder.h"
#include "gen/furnish.h"

namespace budvln::env::gen {
namespace {

using Rgb = std::array<uint8_t, 3>;

// Random points drawn on the floor island to check that it reaches every room.
constexpr int kCoverageSamples = 800;
// Random points drawn on each other island to tell furniture tops from floor.
constexpr int kIslandSamples = 3;

struct Finish {
  Texture texture;
  std::vector<Rgb> colors;
};

// Floor finishes per room type (indexed by RoomType).
const std::array<Finish, kNumRoomTypes>& FloorFinishes() {
  static const auto* f = new std::array<Finish, kNumRoomTypes>{{
      {Texture::kPlanks, {{150, 110, 70}, {170, 130, 85}, {120, 85, 55}}},      // hallway
      {Texture::kPlanks, {{140, 100, 65}, {185, 150, 105}, {100, 70, 45}}},     // living room
      {Texture::kTiles, {{210, 210, 205}, {180, 170, 150}, {90, 90, 95}}},      // kitchen
      {Texture::kCarpet, {{170, 150, 130}, {120, 130, 150}, {150, 120, 120}}},  // bedroom
      {Texture::kTiles, {{230, 230, 235}, {150, 180, 200}, {200, 200, 190}}},   // bathroom
      {Texture::kPlanks, {{160, 115, 75}, {130, 90, 60}, {190, 160, 120}}},     // dining room
      {Texture::kCarpet, {{110, 110, 115}, {90, 110, 90}, {140, 130, 110}}},    // office
  }};
  return *f;
}

const std::array<std::vector<Rgb>, kNumRoomTypes>& WallPaints() {
  static const auto* w = new std::array<std::vector<Rgb>, kNumRoomTypes>{{
      {{235, 230, 220}, {220, 220, 225}},                   // hallway
      {{240, 230, 210}, {215, 225, 215}, {230, 215, 200}},  // living room
      {{245, 245, 240}, {240, 235, 200}, {220, 235, 230}},  // kitchen
      {{215, 220, 240}, {240, 220, 225}, {225, 235, 220}},  // bedroom
      {{230, 240, 245}, {245, 245, 245}, {215, 235, 240}},  // bathroom
      {{245, 225, 200}, {230, 220, 210}, {235, 215, 215}},  // dining room
      {{225, 225, 215}, {210, 220, 230}, {235, 235, 225}},  // office
  }};
  return *w;
}

const Rgb kCeiling{245, 245, 245};

template <typename T>
const T& Pick(const std::vector<T>& v, Rng* rng) {
  return v[rng->UniformInt(v.size())];
}

Scene BuildScene(int index, const HouseLayout& layout, const std::vector<PlacedObject>& objects,
                 Rng* rng) {
  SceneBuilder b(SceneId(index));
  const uint16_t ceiling = b.AddMaterial("ceiling", kCeiling, Texture::kPlain);
  for (size_t i = 0; i < layout.rooms.size(); ++i) {
    const int t = static_cast<int>(layout.types[i]);
    RoomSpec spec = layout.rooms[i];
    const Finish& floor = FloorFinishes()[t];
    spec.floor_material =
        b.AddMaterial(fmt::format("room{}_floor", i), Pick(floor.colors, rng), floor.texture);
    spec.wall_material =
        b.AddMaterial(fmt::format("room{}_wall", i), Pick(WallPaints()[t], rng), Texture::kPaint);
    spec.ceiling_material = ceiling;
    b.AddRoom(spec);
  }
  for (const PlacedObject& o : objects) {
    std::vector<uint16_t> mats;
    for (const Part& p : o.parts) mats.push_back(b.AddMaterial(p.material, p.rgb, p.texture));
    const int32_t id = b.AddObject(o.category, o.color, o.parts[0].box, mats[0], o.room);
    for (size_t k = 1; k < o.parts.size(); ++k) b.AddBox(o.parts[k].box, mats[k], id);
  }
  Scene scene = b.Build();
  for (size_t k = 0; k < objects.size(); ++k) scene.objects[k].bbox = objects[k].bbox;
  return scene;
}

double PolygonDistance(const std::vector<std::array<float, 2>>& poly, float x, float z) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const double ax = poly[j][0], az = poly[j][1], bx = poly[i][0], bz = poly[i][1];
    const double ex = bx - ax, ez = bz - az, len2 = ex * ex + ez * ez;
    double t = len2 > 0 ? ((x - ax) * ex + (z - az) * ez) / len2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    best = std::min(best, std::hypot(x - (ax + t * ex), z - (az + t * ez)));
  }
  return best;
}

bool InPolygon(const std::vector<std::array<float, 2>>& poly, float x, float z) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i][1] > z) != (poly[j][1] > z) &&
        x < (poly[j][0] - poly[i][0]) * (z - poly[i][1]) / (poly[j][1] - poly[i][1]) + poly[i][0]) {
      in = !in;
    }
  }
  return in;
}

}  // namespace

std::string SceneName(int index) { return fmt::format("house_{:03d}", index); }
std::string SceneId(int index) { return "gen/" + SceneName(index); }

int32_t RoomAt(const Scene& scene, const Vec3f& p) {
  for (size_t i = 0; i < scene.rooms.size(); ++i) {
    if (InPolygon(scene.rooms[i].floor_polygon, p[0], p[2])) return static_cast<int32_t>(i);
  }
  return -1;
}

int32_t NearestRoom(const Scene& scene, const Vec3f& p) {
  const int32_t inside = RoomAt(scene, p);
  if (inside >= 0) return inside;
  int32_t best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < scene.rooms.size(); ++i) {
    const double d = PolygonDistance(scene.rooms[i].floor_polygon, p[0], p[2]);
    if (d < best_d) best_d = d, best = static_cast<int32_t>(i);
  }
  return best;
}

std::string VerifyHouse(const Scene& scene, const std::shared_ptr<const NavMesh>& navmesh,
                        int32_t* floor_island) {
  const NavMesh& mesh = *navmesh;
  const int32_t floor = mesh.largest_island();
  if (floor == kNoIsland) return "the navmesh is empty";
  NavQuery q(navmesh);
  Rng rng = Rng::Stream(0, "verify");
  for (int32_t i = 0; i < mesh.num_islands(); ++i) {
    if (i == floor) continue;
    for (int k = 0; k < kIslandSamples; ++k) {
      const NavPoint p = q.RandomPoint(&rng, i);
      if (!p.valid()) continue;
      const int32_t room = RoomAt(scene, p.position);
      const float floor_y = room >= 0 ? scene.rooms[room].floor_y : 0.f;
      if (p.position[1] < floor_y + kFloorIslandMaxHeight) {
        return fmt::format("a floor pocket (island {}) at ({:.2f}, {:.2f})", i, p.position[0],
                           p.position[2]);
      }
    }
  }
  std::vector<int> hits(scene.rooms.size(), 0);
  for (int k = 0; k < kCoverageSamples; ++k) {
    const NavPoint p = q.RandomPoint(&rng, floor);
    const int32_t room = RoomAt(scene, p.position);
    if (room >= 0) ++hits[room];
  }
  for (size_t r = 0; r < hits.size(); ++r) {
    if (hits[r] == 0)
      return fmt::format("room {} ({}) is not on the floor island", r, scene.rooms[r].type);
  }
  *floor_island = floor;
  return "";
}

House GenerateHouse(int index, uint64_t seed, const GenConfig& config,
                    const NavMeshConfig& nav_config) {
  if (config.min_rooms > config.max_rooms) {
    Fail("gen.min_rooms ({}) is above gen.max_rooms ({})", config.min_rooms, config.max_rooms);
  }
  std::string why;
  for (int attempt = 0; attempt < config.max_house_attempts; ++attempt) {
    Rng rng = Rng::Stream(MixSeed(seed, static_cast<uint64_t>(index)), "house", attempt);
    House h;
    const int rooms = static_cast<int>(rng.UniformRange(config.min_rooms, config.max_rooms));
    h.layout = MakeLayout(rooms, &rng);
    const std::vector<PlacedObject> objects = Furnish(h.layout, &rng);
    h.scene = BuildScene(index, h.layout, objects, &rng);
    h.navmesh = NavMesh::Build(h.scene, nav_config);
    why = VerifyHouse(h.scene, h.navmesh, &h.floor_island);
    if (why.empty()) {
      h.attempts = attempt + 1;
      return h;
    }
  }
  Fail("gen: house {} failed verification {} times (gen.max_house_attempts); last: {}", index,
       config.max_house_attempts, why);
}

}  // namespace budvln::env::gen
