// NavQuery: Detour queries on a shared NavMesh (snap, islands, geodesic
// distance and path, random points, sliding moves).
//
// Geodesic distance follows docs/reference.md: snap both points to the navmesh;
// +infinity if either does not snap or they lie on different islands; else A*
// over polygons plus the string-pulled path, and the distance is the sum of
// that path's 3-D segment lengths.
//
// Thread safety: a NavQuery is NOT thread-safe (Detour's query keeps a node
// pool); give each thread or env its own. Many NavQuery objects may share one
// NavMesh, which they only read. Results depend only on the arguments (never
// on earlier queries), so they are identical across threads and runs.
// Errors: none are thrown; failures are reported in the return values.
#pragma once

#include <memory>
#include <vector>

#include "core/records.h"
#include "core/rng.h"
#include "env/navmesh.h"

namespace budvln::env {

// Half-extents of the box searched when snapping a point (habitat-sim's
// values): 2 m sideways, 4 m vertically.
inline constexpr Vec3f kSnapHalfExtents{2.f, 4.f, 2.f};
// A forward move is a collision when its squared displacement falls short of
// the commanded one by more than this (habitat-sim's epsilon, m^2).
inline constexpr float kCollisionEpsilon = 1e-5f;

class NavQuery {
 public:
  explicit NavQuery(std::shared_ptr<const NavMesh> mesh);
  ~NavQuery();
  NavQuery(NavQuery&&) noexcept;
  NavQuery& operator=(NavQuery&&) noexcept;

  const NavMesh& mesh() const { return *mesh_; }
  const std::shared_ptr<const NavMesh>& shared_mesh() const { return mesh_; }

  // The nearest navmesh point within kSnapHalfExtents; invalid (poly ==
  // kNoPoly) when there is none or `p` is not finite.
  NavPoint Snap(const Vec3f& p);

  // Geodesic distance (see above). The NavPoint overload skips snapping.
  double GeodesicDistance(const Vec3f& a, const Vec3f& b);
  double GeodesicDistance(const NavPoint& a, const NavPoint& b);

  // The string-pulled path from a to b, both ends included. Returns false
  // (and clears *points) when the distance is infinite.
  bool Path(const NavPoint& a, const NavPoint& b, std::vector<Vec3f>* points);
  // The same path in this query's own buffer (valid until its next call):
  // for callers on the query's thread that read it at once (the oracle),
  // so they keep no scratch of their own.
  const std::vector<Vec3f>& Path(const NavPoint& a, const NavPoint& b);

  // A uniformly distributed point (by area) on `island`, or on the whole
  // mesh for kNoIsland. Deterministic given the Rng state. Invalid only when
  // the island does not exist or has no area.
  NavPoint RandomPoint(Rng* rng, int32_t island = kNoIsland);

  struct Move {
    NavPoint end;
    bool collided = false;  // moved less than commanded
  };
  // Moves from `start` toward `target` along the surface (Detour
  // moveAlongSurface), sliding along the boundary; the end height is the
  // navmesh height there. `start` must be valid.
  Move MoveAlongSurface(const NavPoint& start, const Vec3f& target);

 private:
  struct Impl;
  std::shared_ptr<const NavMesh> mesh_;
  std::unique_ptr<Impl> impl_;
  std::vector<Vec3f> path_;  // Path(a, b)'s
};

}  // namespace budvln::env
