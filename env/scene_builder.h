// SceneBuilder: makes a Scene from boxes, quads and rectangular rooms with
// walls and door openings. Used by tests (hand-built scenes with known
// answers), the renderer's tests and the house generator.
//
// Geometry conventions (docs/reference.md): Y up, metres. Every face is wound
// counter-clockwise seen from its front, so (v1 - v0) x (v2 - v0) points out
// of solids, up out of floors and down out of ceilings. Recast treats only
// upward-facing triangles as walkable, so ceilings never become navmesh.
//
// Walls are solid boxes centred on the line they stand on; the walls of two
// rooms that touch lie on the same line, so build a shared wall from one room
// only (RoomSpec::walls) and list the door on both rooms (RoomSpec::doors).
//
// Thread safety: a SceneBuilder is a value with no shared state; use one per
// thread. Errors: invalid arguments (an empty or inverted box, a door outside
// its wall, overlapping doors, an unknown material) throw budvln::Error naming
// the argument.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "env/scene.h"

namespace budvln::env {

// The four sides of an axis-aligned room, named by the direction they face
// outward: kNorth is the side at min z (the agent at yaw 0 faces -Z, "north").
enum class Side : uint8_t { kNorth = 0, kEast = 1, kSouth = 2, kWest = 3 };
inline constexpr int kNumSides = 4;

// Default dimensions of built structure (metres).
inline constexpr float kDefaultWallThickness = 0.1f;
inline constexpr float kDefaultCeilingHeight = 2.7f;
inline constexpr float kDefaultDoorHeight = 2.1f;

// An opening in a straight wall, measured along the wall from its start point.
struct WallOpening {
  float center = 0.f;  // distance from the wall's start point to the opening's centre
  float width = 0.f;
  float height = kDefaultDoorHeight;  // above the wall's base; a lintel fills the rest
};

// A door of a RoomSpec: an opening in one side.
struct DoorSpec {
  Side side = Side::kNorth;
  // World coordinate of the door's centre along its side: x for north and
  // south sides, z for east and west sides.
  float center = 0.f;
  float width = 0.9f;
  float height = kDefaultDoorHeight;
  int32_t to_room = -1;  // the room on the other side (index), -1 for outside
};

// An axis-aligned rectangular room [x0, x1] x [z0, z1].
struct RoomSpec {
  std::string type = "room";  // "kitchen", "bedroom", ...
  float x0 = 0.f, z0 = 0.f, x1 = 0.f, z1 = 0.f;
  float floor_y = 0.f;
  float ceiling_y = kDefaultCeilingHeight;
  uint16_t floor_material = 0;
  uint16_t wall_material = 0;
  bool ceiling = false;  // add a ceiling quad (renderers want one)
  uint16_t ceiling_material = 0;
  // Which sides get a wall, indexed by Side. A side without a wall still
  // records its doors (the neighbour builds the wall with the opening).
  std::array<bool, kNumSides> walls{true, true, true, true};
  float wall_thickness = kDefaultWallThickness;
  std::vector<DoorSpec> doors;
};

class SceneBuilder {
 public:
  explicit SceneBuilder(std::string id);

  // Adds a material and returns its index; a name already added returns the
  // existing index (its colour and texture are not changed).
  uint16_t AddMaterial(const std::string& name, std::array<uint8_t, 3> rgb,
                       Texture texture = Texture::kPlain);

  // One triangle / a planar quad, counter-clockwise seen from the front.
  // `object` is a SceneObject::instance_id or -1 for structure.
  void AddTriangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, uint16_t material,
                   int32_t object = -1);
  void AddQuad(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, uint16_t material,
               int32_t object = -1);

  // A closed axis-aligned box (12 triangles, faces outward).
  void AddBox(const Aabb& box, uint16_t material, int32_t object = -1);
  // A horizontal quad [x0, x1] x [z0, z1] at height y, facing up (a floor)
  // or down (a ceiling).
  void AddFloor(float x0, float z0, float x1, float z1, float y, uint16_t material);
  void AddCeiling(float x0, float z0, float x1, float z1, float y, uint16_t material);

  // A straight wall from (a[0], a[1]) to (b[0], b[1]) in the XZ plane, as
  // boxes from base_y to base_y + height, `thickness` thick, extended by half
  // the thickness past both ends so corners close. Openings are cut from the
  // base up to their height, with a lintel above.
  void AddWall(std::array<float, 2> a, std::array<float, 2> b, float base_y, float height,
               float thickness, uint16_t material, std::vector<WallOpening> openings = {});

  // A room: floor, the requested walls with their door openings, optionally
  // a ceiling, and a Room record (polygon counter-clockwise seen from above,
  // doors on the floor at the middle of each opening). Returns its index.
  int32_t AddRoom(const RoomSpec& spec);

  // A semantic object drawn as a box; returns its instance id (0, 1, ...).
  int32_t AddObject(const std::string& category, const std::string& color, const Aabb& box,
                    uint16_t material, int32_t room = -1);

  size_t num_triangles() const { return scene_.triangles.size(); }
  size_t num_rooms() const { return scene_.rooms.size(); }

  // The scene, with its bounds computed. The builder is left empty.
  Scene Build();

 private:
  uint32_t AddVertex(const Vec3f& v);
  void CheckMaterial(uint16_t material) const;

  Scene scene_;
};

}  // namespace budvln::env
