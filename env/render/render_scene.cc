#include "env/render/render_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "core/error.h"
#include "env/render/embree_scene.h"
#include "env/scene_texture.h"

namespace budvln::env {

namespace {

// How far off a triangle's centroid its two sides are probed for a room (m):
// well inside the thinnest wall's half thickness, well above float noise.
constexpr float kRoomProbeOffset = 0.02f;
// Slack of the height test of a room (m), so floors and ceilings count as in.
constexpr float kRoomHeightSlack = 0.05f;
constexpr float kMaxChannel = 255.f;

Vec3f Sub(const Vec3f& a, const Vec3f& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

Vec3f Cross(const Vec3f& a, const Vec3f& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

Vec3f UnitNormal(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const Vec3f n = Cross(Sub(b, a), Sub(c, a));
  const double len = std::sqrt(double{n[0]} * n[0] + double{n[1]} * n[1] + double{n[2]} * n[2]);
  if (!(len > 0.0)) return {0.f, 1.f, 0.f};  // degenerate: never hit in practice
  return {static_cast<float>(n[0] / len), static_cast<float>(n[1] / len),
          static_cast<float>(n[2] / len)};
}

bool InPolygon(const std::vector<std::array<float, 2>>& poly, float x, float z) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a[1] > z) != (b[1] > z) && x < (b[0] - a[0]) * (z - a[1]) / (b[1] - a[1]) + a[0]) {
      inside = !inside;
    }
  }
  return inside;
}

Vec3f CeilingCentre(const Room& room) {
  // Area-weighted centroid of the polygon; the vertex mean if it is degenerate.
  double area2 = 0, cx = 0, cz = 0, mx = 0, mz = 0;
  const auto& p = room.floor_polygon;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % p.size()];
    const double cross = double{a[0]} * b[1] - double{b[0]} * a[1];
    area2 += cross;
    cx += (double{a[0]} + b[0]) * cross;
    cz += (double{a[1]} + b[1]) * cross;
    mx += a[0];
    mz += a[1];
  }
  if (std::fabs(area2) > std::numeric_limits<double>::epsilon()) {
    return {static_cast<float>(cx / (3 * area2)), room.ceiling_y,
            static_cast<float>(cz / (3 * area2))};
  }
  const double n = p.empty() ? 1.0 : static_cast<double>(p.size());
  return {static_cast<float>(mx / n), room.ceiling_y, static_cast<float>(mz / n)};
}

// The room containing p, else the room whose ceiling centre is nearest
// (surfaces inside door openings, exterior faces); -1 without rooms.
int32_t RoomOf(const Scene& scene, const std::vector<Vec3f>& anchors, const Vec3f& p) {
  const int32_t r = RoomContaining(scene, p);
  if (r >= 0 || anchors.empty()) return r;
  int32_t best = 0;
  float best_d2 = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < anchors.size(); ++i) {
    const Vec3f d = Sub(anchors[i], p);
    const float d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int32_t>(i);
    }
  }
  return best;
}

void Validate(const Scene& s) {
  const size_t nt = s.triangles.size();
  if (s.triangle_material.size() != nt) {
    Fail("scene '{}': {} triangles but {} triangle materials", s.id, nt,
         s.triangle_material.size());
  }
  if (s.rooms.size() > static_cast<size_t>(std::numeric_limits<int16_t>::max())) {
    Fail("scene '{}': {} rooms, more than the renderer supports ({})", s.id, s.rooms.size(),
         std::numeric_limits<int16_t>::max());
  }
  for (size_t t = 0; t < nt; ++t) {
    for (uint32_t v : s.triangles[t]) {
      if (v >= s.vertices.size()) {
        Fail("scene '{}': triangle {} refers to vertex {} of {}", s.id, t, v, s.vertices.size());
      }
    }
    if (s.triangle_material[t] >= s.materials.size()) {
      Fail("scene '{}': triangle {} has material {} of {}", s.id, t, s.triangle_material[t],
           s.materials.size());
    }
  }
  for (const auto& m : s.materials) {
    if (static_cast<int>(m.texture) >= kNumTextures) {
      Fail("scene '{}': material '{}' has unknown texture {}", s.id, m.name,
           static_cast<int>(m.texture));
    }
  }
  if (s.images.size() > static_cast<size_t>(std::numeric_limits<int16_t>::max())) {
    Fail("scene '{}': {} images, more than the renderer supports", s.id, s.images.size());
  }
  CheckSurfaces(s, fmt::format("scene '{}'", s.id));
}

// Texels per metre of triangle t at level 0 of its image (0 if degenerate).
float TexelDensity(const Scene& s, size_t t, const TextureImage& image) {
  const auto& tri = s.triangles[t];
  const Vec3f world = Cross(Sub(s.vertices[tri[1]], s.vertices[tri[0]]),
                            Sub(s.vertices[tri[2]], s.vertices[tri[0]]));
  const auto& a = s.uvs[tri[0]];
  const auto& b = s.uvs[tri[1]];
  const auto& c = s.uvs[tri[2]];
  const double uv_area2 =
      std::fabs(double{b[0] - a[0]} * (c[1] - a[1]) - double{b[1] - a[1]} * (c[0] - a[0])) *
      image.levels[0].width * image.levels[0].height;
  const double world_area2 = std::sqrt(double{world[0]} * world[0] + double{world[1]} * world[1] +
                                       double{world[2]} * world[2]);
  if (!(world_area2 > 0) || !(uv_area2 > 0)) return 0.f;
  return static_cast<float>(std::sqrt(uv_area2 / world_area2));
}

}  // namespace

int32_t RoomContaining(const Scene& scene, const Vec3f& p) {
  for (size_t i = 0; i < scene.rooms.size(); ++i) {
    const Room& room = scene.rooms[i];
    if (room.floor_polygon.size() < 3) continue;
    if (p[1] < room.floor_y - kRoomHeightSlack || p[1] > room.ceiling_y + kRoomHeightSlack) {
      continue;
    }
    if (InPolygon(room.floor_polygon, p[0], p[2])) return static_cast<int32_t>(i);
  }
  return -1;
}

RenderScene::RenderScene(std::shared_ptr<const Scene> scene) : scene_(std::move(scene)) {
  BUDVLN_CHECK(scene_ != nullptr);
  const Scene& s = *scene_;
  Validate(s);
  light_anchors_.reserve(s.rooms.size());
  for (const Room& room : s.rooms) light_anchors_.push_back(CeilingCentre(room));
  triangles_.resize(s.triangles.size());
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    const Vec3f& a = s.vertices[tri[0]];
    const Vec3f& b = s.vertices[tri[1]];
    const Vec3f& c = s.vertices[tri[2]];
    const Vec3f n = UnitNormal(a, b, c);
    const Vec3f centroid = {(a[0] + b[0] + c[0]) / 3.f, (a[1] + b[1] + c[1]) / 3.f,
                            (a[2] + b[2] + c[2]) / 3.f};
    const float o = kRoomProbeOffset;
    const Vec3f front = {centroid[0] + o * n[0], centroid[1] + o * n[1], centroid[2] + o * n[2]};
    const Vec3f back = {centroid[0] - o * n[0], centroid[1] - o * n[1], centroid[2] - o * n[2]};
    const Material& m = s.materials[s.triangle_material[t]];
    ShadeTriangle& st = triangles_[t];
    for (int k = 0; k < 3; ++k) {
      st.normal[k] = n[k];
      st.rgb[k] = static_cast<float>(m.rgb[k]) / kMaxChannel;
    }
    st.room_front = static_cast<int16_t>(RoomOf(s, light_anchors_, front));
    st.room_back = static_cast<int16_t>(RoomOf(s, light_anchors_, back));
    st.texture = m.texture;
    st.image = static_cast<int16_t>(m.image);
  }
  surface_attributes_ =
      !s.normals.empty() || !s.uvs.empty() || !s.colors.empty() || !s.images.empty();
  if (!s.images.empty()) {
    image_triangles_.assign(s.triangles.size(), ImageTriangle{});
    for (size_t t = 0; t < s.triangles.size(); ++t) {
      const int32_t image = s.materials[s.triangle_material[t]].image;
      if (image < 0) continue;
      ImageTriangle& it = image_triangles_[t];
      for (int k = 0; k < 3; ++k) {
        it.uv[k][0] = s.uvs[s.triangles[t][k]][0];
        it.uv[k][1] = s.uvs[s.triangles[t][k]][1];
      }
      it.texel_density = TexelDensity(s, t, s.images[image]);
    }
  }
  BuildLookup();
  embree_ = std::make_unique<EmbreeScene>(s);
}

RenderScene::~RenderScene() = default;

void RenderScene::BuildLookup() {
  const auto no_room = static_cast<int16_t>(scene_->rooms.size());
  lookup_ = triangles_;
  lookup_.push_back(ShadeTriangle{{0.f, 1.f, 0.f}, {0.f, 0.f, 0.f}, -1, -1, Texture::kPlain, -1});
  for (ShadeTriangle& t : lookup_) {
    if (t.room_front < 0) t.room_front = no_room;
    if (t.room_back < 0) t.room_back = no_room;
  }
}

std::shared_ptr<const RenderScene> SharedRenderScene(const std::shared_ptr<const Scene>& scene) {
  BUDVLN_CHECK(scene != nullptr);
  static std::mutex mu;
  static auto* cache = new std::map<const Scene*, std::weak_ptr<const RenderScene>>;
  std::lock_guard<std::mutex> lock(mu);
  // Drop expired entries so the map does not grow with every scene ever seen.
  for (auto it = cache->begin(); it != cache->end();) {
    it = it->second.expired() ? cache->erase(it) : std::next(it);
  }
  auto& slot = (*cache)[scene.get()];
  if (auto live = slot.lock()) return live;
  // Built under the lock: concurrent first users of one scene wait for one
  // build instead of racing to make two.
  auto built = std::make_shared<const RenderScene>(scene);
  slot = built;
  return built;
}

}  // namespace budvln::env
