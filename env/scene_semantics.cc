// The sidecar half of scene_io.h: scene id, materials, objects and rooms as
// JSON. Layout (version 1):
//   {"format": "budvln-scene-semantics", "version": 1, "id": "...",
//    "materials": [{"name", "rgb": [r, g, b], "texture": "planks"}],
//    "objects": [{"instance_id", "category", "color", "room",
//                 "bbox": {"min": [x, y, z], "max": [x, y, z]}}],
//    "rooms": [{"type", "floor_y", "ceiling_y", "floor_polygon": [[x, z], ...],
//               "doors": [{"center": [x, y, z], "width", "to_room"}]}]}
#include <array>
#include <set>
#include <string>

#include "core/error.h"
#include "env/json_fields.h"
#include "env/scene_io.h"

namespace budvln::env {
namespace {

using json_fields::Json;
using json_fields::Where;

constexpr const char* kFormat = "budvln-scene-semantics";
constexpr int kVersion = 1;
constexpr std::array<const char*, kNumTextures> kTextureNames = {"plain", "planks", "tiles",
                                                                 "carpet", "paint"};
constexpr int kMaxChannel = 255;

Json Vec(const Vec3f& v) { return Json::array({v[0], v[1], v[2]}); }

Vec3f ToVec3f(const std::array<double, 3>& a) {
  return {static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(a[2])};
}

std::string Index(const std::string& name, size_t i) {
  return name + "[" + std::to_string(i) + "]";
}

}  // namespace

std::string SemanticsToJson(const Scene& scene) {
  Json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["id"] = scene.id;
  Json materials = Json::array();
  for (const Material& m : scene.materials) {
    materials.push_back({{"name", m.name},
                         {"rgb", {m.rgb[0], m.rgb[1], m.rgb[2]}},
                         {"texture", kTextureNames[static_cast<int>(m.texture)]}});
  }
  j["materials"] = std::move(materials);
  Json objects = Json::array();
  for (const SceneObject& o : scene.objects) {
    objects.push_back({{"instance_id", o.instance_id},
                       {"category", o.category},
                       {"color", o.color},
                       {"room", o.room},
                       {"bbox", {{"min", Vec(o.bbox.min)}, {"max", Vec(o.bbox.max)}}}});
  }
  j["objects"] = std::move(objects);
  Json rooms = Json::array();
  for (const Room& r : scene.rooms) {
    Json polygon = Json::array();
    for (const auto& p : r.floor_polygon) polygon.push_back({p[0], p[1]});
    Json doors = Json::array();
    for (const Door& d : r.doors) {
      doors.push_back({{"center", Vec(d.center)}, {"width", d.width}, {"to_room", d.to_room}});
    }
    rooms.push_back({{"type", r.type},
                     {"floor_y", r.floor_y},
                     {"ceiling_y", r.ceiling_y},
                     {"floor_polygon", std::move(polygon)},
                     {"doors", std::move(doors)}});
  }
  j["rooms"] = std::move(rooms);
  return j.dump(1) + "\n";
}

void ApplySemanticsJson(const std::string& text, const std::string& file, Scene* scene) {
  const Json j = json_fields::Parse(text, file);
  const Where top{file, ""};
  if (json_fields::String(j, "format", top) != kFormat) {
    json_fields::FailAt(top, "format", std::string("expected '") + kFormat + "'");
  }
  if (json_fields::Int(j, "version", top) != kVersion) {
    json_fields::FailAt(top, "version", "unsupported version");
  }
  Scene s = *scene;
  s.id = json_fields::String(j, "id", top);

  const Json& materials = json_fields::Array(j, "materials", top);
  if (materials.size() != s.materials.size()) {
    json_fields::FailAt(top, "materials",
                        "has " + std::to_string(materials.size()) + " entries, the .glb " +
                            std::to_string(s.materials.size()));
  }
  for (size_t i = 0; i < materials.size(); ++i) {
    const Where w{file, Index("materials", i)};
    Material& m = s.materials[i];
    m.name = json_fields::String(materials[i], "name", w);
    const auto rgb = json_fields::Numbers<3>(materials[i], "rgb", w);
    for (int c = 0; c < 3; ++c) {
      if (rgb[c] < 0 || rgb[c] > kMaxChannel || rgb[c] != static_cast<int>(rgb[c])) {
        json_fields::FailAt(w, "rgb", "expected integers in [0, 255]");
      }
      m.rgb[c] = static_cast<uint8_t>(rgb[c]);
    }
    const std::string texture = json_fields::String(materials[i], "texture", w);
    bool found = false;
    for (int t = 0; t < kNumTextures; ++t) {
      if (texture == kTextureNames[t]) {
        m.texture = static_cast<Texture>(t);
        found = true;
      }
    }
    if (!found) json_fields::FailAt(w, "texture", "unknown texture '" + texture + "'");
  }

  s.objects.clear();
  const Json& objects = json_fields::Array(j, "objects", top);
  for (size_t i = 0; i < objects.size(); ++i) {
    const Where w{file, Index("objects", i)};
    SceneObject o;
    o.instance_id = static_cast<int32_t>(json_fields::Int(objects[i], "instance_id", w));
    o.category = json_fields::String(objects[i], "category", w);
    o.color = json_fields::String(objects[i], "color", w);
    o.room = static_cast<int32_t>(json_fields::Int(objects[i], "room", w));
    const Json& bbox = json_fields::Field(objects[i], "bbox", w);
    o.bbox.min = ToVec3f(json_fields::Numbers<3>(bbox, "min", w.Sub("bbox")));
    o.bbox.max = ToVec3f(json_fields::Numbers<3>(bbox, "max", w.Sub("bbox")));
    s.objects.push_back(std::move(o));
  }

  s.rooms.clear();
  const Json& rooms = json_fields::Array(j, "rooms", top);
  for (size_t i = 0; i < rooms.size(); ++i) {
    const Where w{file, Index("rooms", i)};
    Room r;
    r.type = json_fields::String(rooms[i], "type", w);
    r.floor_y = static_cast<float>(json_fields::Number(rooms[i], "floor_y", w));
    r.ceiling_y = static_cast<float>(json_fields::Number(rooms[i], "ceiling_y", w));
    const Json& polygon = json_fields::Array(rooms[i], "floor_polygon", w);
    for (size_t k = 0; k < polygon.size(); ++k) {
      const auto p = json_fields::NumbersAt<2>(polygon[k], w, Index("floor_polygon", k));
      r.floor_polygon.push_back({static_cast<float>(p[0]), static_cast<float>(p[1])});
    }
    const Json& doors = json_fields::Array(rooms[i], "doors", w);
    for (size_t k = 0; k < doors.size(); ++k) {
      const Where dw = w.Sub(Index("doors", k));
      Door d;
      d.center = ToVec3f(json_fields::Numbers<3>(doors[k], "center", dw));
      d.width = static_cast<float>(json_fields::Number(doors[k], "width", dw));
      d.to_room = static_cast<int32_t>(json_fields::Int(doors[k], "to_room", dw));
      r.doors.push_back(d);
    }
    s.rooms.push_back(std::move(r));
  }
  std::set<int32_t> ids;
  for (const SceneObject& o : s.objects) ids.insert(o.instance_id);
  for (size_t t = 0; t < s.triangle_object.size(); ++t) {
    const int32_t o = s.triangle_object[t];
    if (o != -1 && ids.count(o) == 0) {
      Fail("{}: triangle {} of the .glb belongs to object {}, which 'objects' does not list", file,
           t, o);
    }
  }
  *scene = std::move(s);
}

}  // namespace budvln::env
