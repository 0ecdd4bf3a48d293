// A scene: the static world of one house. Triangles with a material each, the
// semantic objects (furniture, landmarks) and rooms. Loaded once and shared,
// read-only, by every env, renderer and thread that uses it (see SceneCache in
// scene_cache.h; files in scene_io.h); nothing here changes after loading.
//
// Coordinates follow docs/reference.md: Y up, metres; the floor of a house is
// usually at y = 0.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/records.h"

namespace budvln::env {

struct Aabb {
  Vec3f min{};
  Vec3f max{};
};

// How a material's surface is patterned; computed from world coordinates by
// the renderers, so no texture images are needed.
enum class Texture : uint8_t {
  kPlain = 0,   // flat base colour
  kPlanks = 1,  // wooden floor planks
  kTiles = 2,   // square tiles with grout lines
  kCarpet = 3,  // fine value noise
  kPaint = 4,   // painted wall: faint large-scale mottling
};
inline constexpr int kNumTextures = 5;

struct Material {
  std::string name;              // e.g. "kitchen_floor", "sofa_red"
  std::array<uint8_t, 3> rgb{};  // base colour (sRGB)
  Texture texture = Texture::kPlain;
  // Index into Scene::images when the base colour is an image (a foreign
  // file's baseColorTexture, with its baseColorFactor baked in), sampled at
  // the vertices' uvs; rgb is then unused. -1: no image.
  int32_t image = -1;
};

// How texture coordinates outside [0, 1] map into an image (glTF sampler
// wrapS / wrapT).
enum class Wrap : uint8_t { kRepeat = 0, kClamp = 1, kMirror = 2 };

// A decoded base-colour image with its mip levels: level 0 as decoded (sRGB
// bytes, RGB, row 0 the top of the image, which is v = 0), each next level
// half the size (rounded down, at least 1) down to 1x1, averaged in linear
// light (env/scene_texture.h). u runs along a row, v down the rows.
struct MipLevel {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3
};
struct TextureImage {
  std::string name;  // where it came from, for logs and errors
  std::vector<MipLevel> levels;
  Wrap wrap_u = Wrap::kRepeat;
  Wrap wrap_v = Wrap::kRepeat;
};

// A semantic object: one piece of furniture or a landmark.
struct SceneObject {
  int32_t instance_id = 0;  // unique within the scene; triangle_object refers to it
  std::string category;     // "sofa", "plant", ...
  std::string color;        // colour name used in instructions: "red", "blue", ...
  Aabb bbox;
  int32_t room = -1;  // index into Scene::rooms, -1 if none
};

struct Door {
  Vec3f center{};        // on the floor, in the middle of the opening
  float width = 0.f;     // width of the opening (m)
  int32_t to_room = -1;  // the room on the other side, -1 for outside
};

struct Room {
  std::string type;  // "kitchen", "bedroom", ...
  // Floor outline in the XZ plane, counter-clockwise seen from above.
  std::vector<std::array<float, 2>> floor_polygon;
  float floor_y = 0.f;
  float ceiling_y = 2.7f;
  std::vector<Door> doors;
};

struct Scene {
  std::string id;  // e.g. "gen/house_003" (the dataset's scene_id without ".glb")
  std::vector<Vec3f> vertices;
  // Per-vertex attributes of foreign files (glTF NORMAL, TEXCOORD_0,
  // COLOR_0): each is empty, or has one entry per vertex. normals are unit
  // shading normals in the world frame ((0, 0, 0) where a primitive had
  // none: the triangle's own normal is used); colors multiply the base
  // colour (sRGB-encoded, in [0, 1]; (1, 1, 1) where a primitive had none).
  // Our own generated scenes have none of them.
  std::vector<Vec3f> normals;
  std::vector<std::array<float, 2>> uvs;
  std::vector<Vec3f> colors;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint16_t> triangle_material;  // index into materials, one per triangle
  std::vector<int32_t> triangle_object;     // SceneObject::instance_id, or -1 (structure)
  std::vector<Material> materials;
  std::vector<TextureImage> images;  // Material::image indexes here
  std::vector<SceneObject> objects;
  std::vector<Room> rooms;
  Aabb bounds;  // of all vertices
};

}  // namespace budvln::env
