// RenderScene: everything the renderers need from one Scene, built once and
// shared read-only by every renderer and thread that draws it:
//
//   Scene (shared_ptr<const>) --> RenderScene --+--> per-triangle shading data
//                                               +--> one ceiling light per room
//                                               +--> committed Embree scene (BVH)
//
// Each triangle's shading record names the room on each of its sides (probed
// just off its centroid along +/- its normal), so a wall between two rooms is
// lit by the light of whichever room the camera looks from.
//
// Thread safety: immutable after construction; every const method may be
// called from any number of threads at once. SharedRenderScene() is
// thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/records.h"
#include "env/scene.h"

namespace budvln::env {

class EmbreeScene;  // embree_scene.h, private to env/render

// Shading inputs of one triangle (32 bytes, read per hit by the ray caster).
struct ShadeTriangle {
  float normal[3];          // unit geometric normal, (v1 - v0) x (v2 - v0)
  float rgb[3];             // base colour in [0, 1]
  int16_t room_front = -1;  // room on the side the normal points to, or -1
  int16_t room_back = -1;   // room on the other side, or -1
  Texture texture = Texture::kPlain;
  int16_t image = -1;  // Scene::images index of the material's image, or -1
};
static_assert(sizeof(ShadeTriangle) == 32, "one record per hit: keep it half a cache line");

struct ImageTriangle {
  float uv[3][2];  // of vertices 0, 1, 2
  float texel_density;
  float unused;  // pads the record to 32 bytes
};

class RenderScene {
 public:
  // Validates `scene` (indices in range, one material per triangle) and
  // builds the shading data and the Embree scene. Throws Error naming the
  // scene and the bad field, or on an Embree failure. Expensive (a BVH
  // build): do it once per loaded scene, e.g. through SharedRenderScene().
  explicit RenderScene(std::shared_ptr<const Scene> scene);
  ~RenderScene();
  RenderScene(const RenderScene&) = delete;
  RenderScene& operator=(const RenderScene&) = delete;

  const Scene& scene() const { return *scene_; }
  const std::vector<ShadeTriangle>& triangles() const { return triangles_; }
  // triangles() for the ray caster's lookups: one more record at index n (a
  // sentinel: normal +Y, black, plain) that rays which hit nothing read, and
  // a side without a room stores rooms.size() (a renderer's "no light"
  // sentinel) instead of -1, so no lane needs a branch.
  const std::vector<ShadeTriangle>& lookup() const { return lookup_; }
  // Per room: the centre of its ceiling (floor polygon centroid at
  // ceiling_y); a renderer hangs the light render.light_drop_m below it.
  const std::vector<Vec3f>& light_anchors() const { return light_anchors_; }
  // Per triangle, what sampling its image needs in one record (the ray
  // caster reads it per hit): its vertices' uvs and its level-0 texel
  // density (texels per metre, shading.h ImageLod); zeros when its
  // material has no image; empty when no material has one.
  const std::vector<ImageTriangle>& image_triangles() const { return image_triangles_; }
  // Whether the scene has vertex normals, uvs, colours or images (a foreign
  // file's, scene.h): the renderers' slower per-pixel path, off for
  // generated scenes.
  bool has_surface_attributes() const { return surface_attributes_; }
  const EmbreeScene& embree() const { return *embree_; }

 private:
  void BuildLookup();

  std::shared_ptr<const Scene> scene_;
  std::vector<ShadeTriangle> triangles_;
  std::vector<ShadeTriangle> lookup_;
  std::vector<Vec3f> light_anchors_;
  std::vector<ImageTriangle> image_triangles_;
  bool surface_attributes_ = false;
  std::unique_ptr<EmbreeScene> embree_;
};

// The RenderScene of `scene`, built on first use and shared while anyone
// holds it (a process-wide cache keyed by the Scene object; entries are
// dropped when the last holder lets go). Throws like the constructor.
// From a SceneCache entry, alias the LoadedScene so it stays alive:
//   SharedRenderScene(std::shared_ptr<const Scene>(loaded, &loaded->scene))
std::shared_ptr<const RenderScene> SharedRenderScene(const std::shared_ptr<const Scene>& scene);

// Index of the room whose floor polygon (XZ) and height range contain p, or
// -1. Exposed for tests.
int32_t RoomContaining(const Scene& scene, const Vec3f& p);

}  // namespace budvln::env
