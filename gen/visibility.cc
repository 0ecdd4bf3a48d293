#include "gen/visibility.h"

#include <cmath>
#include <limits>

#include "core/error.h"
#include "env/render/embree_scene.h"

namespace budvln::env::gen {
namespace {

// Rays start this far from the eye and may end this short of the target (m).
constexpr float kRayEpsilon = 1e-3f;
// Heights of the target points, as fractions of the object's box height.
constexpr float kTargetHeights[] = {0.5f, 0.85f};

}  // namespace

Visibility::Visibility(const Scene& scene)
    : scene_(scene), embree_(std::make_unique<EmbreeScene>(scene)) {}

Visibility::~Visibility() = default;

int32_t Visibility::FirstHit(const Vec3f& origin, const Vec3f& direction,
                             float max_distance) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = origin[0], rh.ray.org_y = origin[1], rh.ray.org_z = origin[2];
  rh.ray.dir_x = direction[0], rh.ray.dir_y = direction[1], rh.ray.dir_z = direction[2];
  rh.ray.tnear = kRayEpsilon;
  rh.ray.tfar = max_distance;
  rh.ray.mask = std::numeric_limits<unsigned>::max();
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(embree_->handle(), &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -2;
  BUDVLN_CHECK_LT(rh.hit.primID, scene_.triangle_object.size());
  return scene_.triangle_object[rh.hit.primID];
}

bool Visibility::Visible(const Vec3f& feet, int32_t instance_id) const {
  BUDVLN_CHECK(instance_id >= 0 && static_cast<size_t>(instance_id) < scene_.objects.size());
  const Aabb& b = scene_.objects[instance_id].bbox;
  const Vec3f eye{feet[0], feet[1] + kEyeHeight, feet[2]};
  for (float h : kTargetHeights) {
    const Vec3f target{(b.min[0] + b.max[0]) / 2, b.min[1] + h * (b.max[1] - b.min[1]),
                       (b.min[2] + b.max[2]) / 2};
    const Vec3f d{target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
    const float len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (len < kRayEpsilon || len > kMaxSightDistance) continue;
    const Vec3f dir{d[0] / len, d[1] / len, d[2] / len};
    if (FirstHit(eye, dir, len + kRayEpsilon) == instance_id) return true;
  }
  return false;
}

}  // namespace budvln::env::gen
