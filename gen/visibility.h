// Visibility of scene objects from a point: a ray check against the scene's
// triangles (Embree, through env/render's EmbreeScene). An object is visible
// from an eye point when a ray toward one of a few points of its bounding
// box first hits a triangle of that object, within kMaxSightDistance.
//
// Thread safety: immutable after construction; Visible() may be called from
// any number of threads at once (Embree traces a committed scene
// concurrently). Results depend only on the arguments.
#pragma once

#include <cstdint>
#include <memory>

#include "env/scene.h"

namespace budvln::env {
class EmbreeScene;
}

namespace budvln::env::gen {

// The camera height of the agent above its feet (docs/reference.md: 1.25 m).
inline constexpr float kEyeHeight = 1.25f;
// Objects farther than this are never visible (m).
inline constexpr float kMaxSightDistance = 12.f;

class Visibility {
 public:
  // Builds the ray-tracing structure of `scene`, which must outlive this.
  explicit Visibility(const Scene& scene);
  ~Visibility();
  Visibility(const Visibility&) = delete;
  Visibility& operator=(const Visibility&) = delete;

  // Whether object `instance_id` is visible from a point on the floor (the
  // eye is kEyeHeight above `feet`).
  bool Visible(const Vec3f& feet, int32_t instance_id) const;

  // The instance id of the first thing hit along the ray, -1 for structure
  // (walls, floors), -2 when nothing is hit within `max_distance`.
  int32_t FirstHit(const Vec3f& origin, const Vec3f& direction, float max_distance) const;

 private:
  const Scene& scene_;
  std::unique_ptr<EmbreeScene> embree_;
};

}  // namespace budvln::env::gen
