#include "env/scene_builder.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"

namespace budvln::env {
namespace {

// Openings narrower than this, or solid pieces shorter than this, are not
// built (they would be degenerate triangles).
constexpr float kMinPiece = 1e-4f;

Vec3f Sub(const Vec3f& a, const Vec3f& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

Vec3f Cross(const Vec3f& a, const Vec3f& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

float Dot(const Vec3f& a, const Vec3f& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

void CheckBox(const Aabb& box, const char* what) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(box.min[i]) || !std::isfinite(box.max[i]) || !(box.min[i] < box.max[i])) {
      Fail("SceneBuilder: {} box has an empty or non-finite extent on axis {}", what, i);
    }
  }
}

}  // namespace

SceneBuilder::SceneBuilder(std::string id) { scene_.id = std::move(id); }

uint16_t SceneBuilder::AddMaterial(const std::string& name, std::array<uint8_t, 3> rgb,
                                   Texture texture) {
  for (size_t i = 0; i < scene_.materials.size(); ++i) {
    if (scene_.materials[i].name == name) return static_cast<uint16_t>(i);
  }
  if (scene_.materials.size() >= UINT16_MAX) Fail("SceneBuilder: too many materials");
  scene_.materials.push_back(Material{name, rgb, texture, -1});
  return static_cast<uint16_t>(scene_.materials.size() - 1);
}

void SceneBuilder::CheckMaterial(uint16_t material) const {
  if (material >= scene_.materials.size()) {
    Fail("SceneBuilder: material index {} not added (have {})", material, scene_.materials.size());
  }
}

uint32_t SceneBuilder::AddVertex(const Vec3f& v) {
  scene_.vertices.push_back(v);
  return static_cast<uint32_t>(scene_.vertices.size() - 1);
}

void SceneBuilder::AddTriangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, uint16_t material,
                               int32_t object) {
  CheckMaterial(material);
  const uint32_t ia = AddVertex(a), ib = AddVertex(b), ic = AddVertex(c);
  scene_.triangles.push_back({ia, ib, ic});
  scene_.triangle_material.push_back(material);
  scene_.triangle_object.push_back(object);
}

void SceneBuilder::AddQuad(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d,
                           uint16_t material, int32_t object) {
  CheckMaterial(material);
  const uint32_t ia = AddVertex(a), ib = AddVertex(b), ic = AddVertex(c), id = AddVertex(d);
  scene_.triangles.push_back({ia, ib, ic});
  scene_.triangles.push_back({ia, ic, id});
  scene_.triangle_material.insert(scene_.triangle_material.end(), 2, material);
  scene_.triangle_object.insert(scene_.triangle_object.end(), 2, object);
}

void SceneBuilder::AddBox(const Aabb& box, uint16_t material, int32_t object) {
  CheckBox(box, "AddBox");
  const Vec3f& lo = box.min;
  const Vec3f& hi = box.max;
  // Corner k has x = hi if bit 0, y = hi if bit 1, z = hi if bit 2.
  auto corner = [&](int k) -> Vec3f {
    return {(k & 1) ? hi[0] : lo[0], (k & 2) ? hi[1] : lo[1], (k & 4) ? hi[2] : lo[2]};
  };
  struct Face {
    std::array<int, 4> corners;
    Vec3f normal;
  };
  const Face faces[] = {{{0, 2, 6, 4}, {-1, 0, 0}}, {{1, 5, 7, 3}, {1, 0, 0}},   // -x, +x
                        {{0, 4, 5, 1}, {0, -1, 0}}, {{2, 3, 7, 6}, {0, 1, 0}},   // -y, +y
                        {{0, 1, 3, 2}, {0, 0, -1}}, {{4, 6, 7, 5}, {0, 0, 1}}};  // -z, +z
  for (const Face& f : faces) {
    Vec3f a = corner(f.corners[0]), b = corner(f.corners[1]);
    Vec3f c = corner(f.corners[2]), d = corner(f.corners[3]);
    // Wind so the face normal points outward whatever the table's order.
    if (Dot(Cross(Sub(b, a), Sub(c, a)), f.normal) < 0) std::swap(b, d);
    AddQuad(a, b, c, d, material, object);
  }
}

void SceneBuilder::AddFloor(float x0, float z0, float x1, float z1, float y, uint16_t material) {
  if (!(x0 < x1) || !(z0 < z1)) Fail("SceneBuilder: AddFloor needs x0 < x1 and z0 < z1");
  // Counter-clockwise seen from above (+Y): the normal points up.
  AddQuad({x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0}, material);
}

void SceneBuilder::AddCeiling(float x0, float z0, float x1, float z1, float y, uint16_t material) {
  if (!(x0 < x1) || !(z0 < z1)) Fail("SceneBuilder: AddCeiling needs x0 < x1 and z0 < z1");
  AddQuad({x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}, material);
}

void SceneBuilder::AddWall(std::array<float, 2> a, std::array<float, 2> b, float base_y,
                           float height, float thickness, uint16_t material,
                           std::vector<WallOpening> openings) {
  const float dx = b[0] - a[0], dz = b[1] - a[1];
  const float length = std::sqrt(dx * dx + dz * dz);
  if (!(length > kMinPiece) || !(height > 0) || !(thickness > 0)) {
    Fail("SceneBuilder: AddWall needs a positive length, height and thickness");
  }
  const bool along_x = std::abs(dz) < kMinPiece;
  const bool along_z = std::abs(dx) < kMinPiece;
  if (!along_x && !along_z) Fail("SceneBuilder: AddWall supports axis-aligned walls only");
  std::sort(openings.begin(), openings.end(),
            [](const WallOpening& l, const WallOpening& r) { return l.center < r.center; });
  // Solid intervals along the wall, in [-thickness/2, length + thickness/2].
  const float half = thickness / 2;
  float cursor = -half;
  std::vector<std::pair<float, float>> solid;
  std::vector<std::pair<WallOpening, std::pair<float, float>>> holes;
  for (const WallOpening& o : openings) {
    const float s0 = o.center - o.width / 2, s1 = o.center + o.width / 2;
    if (!(o.width > kMinPiece) || s0 < half || s1 > length - half) {
      Fail("SceneBuilder: wall opening at {} (width {}) is outside the wall of length {}", o.center,
           o.width, length);
    }
    if (s0 < cursor) Fail("SceneBuilder: wall openings at {} overlap", o.center);
    if (!(o.height > 0) || o.height > height) {
      Fail("SceneBuilder: wall opening height {} not in (0, {}]", o.height, height);
    }
    if (s0 - cursor > kMinPiece) solid.push_back({cursor, s0});
    holes.push_back({o, {s0, s1}});
    cursor = s1;
  }
  if (length + half - cursor > kMinPiece) solid.push_back({cursor, length + half});

  // Maps an interval along the wall and a height range to a box.
  const float sign = along_x ? (dx > 0 ? 1.f : -1.f) : (dz > 0 ? 1.f : -1.f);
  auto box = [&](float s0, float s1, float y0, float y1) {
    Aabb r;
    const float p0 = (along_x ? a[0] : a[1]) + sign * s0;
    const float p1 = (along_x ? a[0] : a[1]) + sign * s1;
    const float q = along_x ? a[1] : a[0];
    const float lo = std::min(p0, p1), hi = std::max(p0, p1);
    if (along_x) {
      r.min = {lo, y0, q - half};
      r.max = {hi, y1, q + half};
    } else {
      r.min = {q - half, y0, lo};
      r.max = {q + half, y1, hi};
    }
    return r;
  };
  for (const auto& [s0, s1] : solid) AddBox(box(s0, s1, base_y, base_y + height), material);
  for (const auto& [o, span] : holes) {
    if (height - o.height > kMinPiece) {
      AddBox(box(span.first, span.second, base_y + o.height, base_y + height), material);
    }
  }
}

int32_t SceneBuilder::AddRoom(const RoomSpec& spec) {
  if (!(spec.x0 < spec.x1) || !(spec.z0 < spec.z1)) {
    Fail("SceneBuilder: room '{}' needs x0 < x1 and z0 < z1", spec.type);
  }
  if (!(spec.ceiling_y > spec.floor_y)) {
    Fail("SceneBuilder: room '{}' needs ceiling_y > floor_y", spec.type);
  }
  AddFloor(spec.x0, spec.z0, spec.x1, spec.z1, spec.floor_y, spec.floor_material);
  if (spec.ceiling) {
    AddCeiling(spec.x0, spec.z0, spec.x1, spec.z1, spec.ceiling_y, spec.ceiling_material);
  }
  Room room;
  room.type = spec.type;
  room.floor_y = spec.floor_y;
  room.ceiling_y = spec.ceiling_y;
  room.floor_polygon = {
      {spec.x0, spec.z0}, {spec.x0, spec.z1}, {spec.x1, spec.z1}, {spec.x1, spec.z0}};
  // Each side runs from its start corner in +x or +z.
  const std::array<std::array<float, 2>, kNumSides> starts = {
      {{spec.x0, spec.z0}, {spec.x1, spec.z0}, {spec.x0, spec.z1}, {spec.x0, spec.z0}}};
  const std::array<std::array<float, 2>, kNumSides> ends = {
      {{spec.x1, spec.z0}, {spec.x1, spec.z1}, {spec.x1, spec.z1}, {spec.x0, spec.z1}}};
  for (int side = 0; side < kNumSides; ++side) {
    const bool along_x =
        side == static_cast<int>(Side::kNorth) || side == static_cast<int>(Side::kSouth);
    const float origin = along_x ? starts[side][0] : starts[side][1];
    std::vector<WallOpening> openings;
    for (const DoorSpec& d : spec.doors) {
      if (static_cast<int>(d.side) != side) continue;
      openings.push_back(WallOpening{d.center - origin, d.width, d.height});
      Door door;
      door.width = d.width;
      door.to_room = d.to_room;
      door.center = along_x ? Vec3f{d.center, spec.floor_y, starts[side][1]}
                            : Vec3f{starts[side][0], spec.floor_y, d.center};
      room.doors.push_back(door);
    }
    if (spec.walls[side]) {
      AddWall(starts[side], ends[side], spec.floor_y, spec.ceiling_y - spec.floor_y,
              spec.wall_thickness, spec.wall_material, std::move(openings));
    }
  }
  scene_.rooms.push_back(std::move(room));
  return static_cast<int32_t>(scene_.rooms.size() - 1);
}

int32_t SceneBuilder::AddObject(const std::string& category, const std::string& color,
                                const Aabb& box, uint16_t material, int32_t room) {
  CheckBox(box, "AddObject");
  const auto id = static_cast<int32_t>(scene_.objects.size());
  AddBox(box, material, id);
  scene_.objects.push_back(SceneObject{id, category, color, box, room});
  return id;
}

Scene SceneBuilder::Build() {
  Scene out = std::move(scene_);
  scene_ = Scene{};
  scene_.id = out.id;
  if (!out.vertices.empty()) {
    out.bounds.min = out.bounds.max = out.vertices[0];
    for (const Vec3f& v : out.vertices) {
      for (int i = 0; i < 3; ++i) {
        out.bounds.min[i] = std::min(out.bounds.min[i], v[i]);
        out.bounds.max[i] = std::max(out.bounds.max[i], v[i]);
      }
    }
  }
  return out;
}

}  // namespace budvln::env
