#include "env/nav_query.h"

#include <DetourCommon.h>
#include <DetourNavMeshQuery.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/error.h"
#include "env/navmesh_impl.h"

namespace budvln::env {
namespace {

// Detour's node pool limit (it indexes nodes with 16 bits); enough for A*
// across any single-tile house.
constexpr int kMaxSearchNodes = 65535;
// Longest polygon corridor and straightened path we accept.
constexpr int kMaxPathPolys = 8192;
constexpr int kMaxStraightPoints = 2048;
// Polygons one sliding move may cross.
constexpr int kMaxVisited = 16;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

double Length(const float* a, const float* b) {
  const double dx = static_cast<double>(b[0]) - a[0];
  const double dy = static_cast<double>(b[1]) - a[1];
  const double dz = static_cast<double>(b[2]) - a[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

struct NavQuery::Impl {
  dtNavMeshQuery* query = nullptr;
  dtQueryFilter filter;
  std::vector<dtPolyRef> polys = std::vector<dtPolyRef>(kMaxPathPolys);
  std::vector<float> straight = std::vector<float>(kMaxStraightPoints * 3);
  ~Impl() { dtFreeNavMeshQuery(query); }

  // The corridor from a to b into `polys`; its length, or 0 if unreachable.
  int Corridor(const NavPoint& a, const NavPoint& b) {
    int n = 0;
    const dtStatus s = query->findPath(static_cast<dtPolyRef>(a.poly),
                                       static_cast<dtPolyRef>(b.poly), a.position.data(),
                                       b.position.data(), &filter, polys.data(), &n, kMaxPathPolys);
    if (dtStatusFailed(s) || n == 0 || polys[n - 1] != static_cast<dtPolyRef>(b.poly)) return 0;
    return n;
  }

  // String-pulls the corridor; the number of points, or 0 on failure.
  int Straighten(const NavPoint& a, const NavPoint& b, int n) {
    int ns = 0;
    const dtStatus s =
        query->findStraightPath(a.position.data(), b.position.data(), polys.data(), n,
                                straight.data(), nullptr, nullptr, &ns, kMaxStraightPoints);
    if (dtStatusFailed(s) || dtStatusDetail(s, DT_BUFFER_TOO_SMALL)) return 0;
    return ns;
  }
};

NavQuery::NavQuery(std::shared_ptr<const NavMesh> mesh)
    : mesh_(std::move(mesh)), impl_(std::make_unique<Impl>()) {
  BUDVLN_CHECK(mesh_ != nullptr);
  impl_->query = dtAllocNavMeshQuery();
  BUDVLN_CHECK(impl_->query != nullptr) << "out of memory";
  BUDVLN_CHECK(!dtStatusFailed(impl_->query->init(mesh_->impl().mesh, kMaxSearchNodes)));
  impl_->filter.setIncludeFlags(kWalkableFlag);
  impl_->filter.setExcludeFlags(0);
}

NavQuery::~NavQuery() = default;
NavQuery::NavQuery(NavQuery&&) noexcept = default;
NavQuery& NavQuery::operator=(NavQuery&&) noexcept = default;

NavPoint NavQuery::Snap(const Vec3f& p) {
  NavPoint out;
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return out;
  dtPolyRef ref = 0;
  float nearest[3];
  const dtStatus s = impl_->query->findNearestPoly(p.data(), kSnapHalfExtents.data(),
                                                   &impl_->filter, &ref, nearest);
  if (dtStatusFailed(s) || ref == 0) return out;
  out.position = {nearest[0], nearest[1], nearest[2]};
  out.poly = ref;
  out.island = mesh_->island(ref);
  return out;
}

double NavQuery::GeodesicDistance(const Vec3f& a, const Vec3f& b) {
  return GeodesicDistance(Snap(a), Snap(b));
}

double NavQuery::GeodesicDistance(const NavPoint& a, const NavPoint& b) {
  if (!a.valid() || !b.valid() || a.island != b.island) return kInfinity;
  if (a.poly == b.poly) return Length(a.position.data(), b.position.data());
  const int n = impl_->Corridor(a, b);
  if (n == 0) return kInfinity;
  const int ns = impl_->Straighten(a, b, n);
  if (ns == 0) return kInfinity;
  double d = 0;
  for (int i = 1; i < ns; ++i) {
    d += Length(&impl_->straight[(i - 1) * 3], &impl_->straight[i * 3]);
  }
  return d;
}

bool NavQuery::Path(const NavPoint& a, const NavPoint& b, std::vector<Vec3f>* points) {
  points->clear();
  if (!a.valid() || !b.valid() || a.island != b.island) return false;
  if (a.poly == b.poly) {
    *points = {a.position, b.position};
    return true;
  }
  const int n = impl_->Corridor(a, b);
  const int ns = n == 0 ? 0 : impl_->Straighten(a, b, n);
  if (ns == 0) return false;
  for (int i = 0; i < ns; ++i) {
    const float* v = &impl_->straight[i * 3];
    points->push_back({v[0], v[1], v[2]});
  }
  return true;
}

const std::vector<Vec3f>& NavQuery::Path(const NavPoint& a, const NavPoint& b) {
  Path(a, b, &path_);
  return path_;
}

NavPoint NavQuery::RandomPoint(Rng* rng, int32_t island) {
  const NavMesh::Impl& m = mesh_->impl();
  NavPoint out;
  int poly = -1;
  if (island == kNoIsland) {
    // Pick an island by area, then a polygon within it.
    double total = 0;
    for (double a : m.island_area) total += a;
    if (!(total > 0)) return out;
    double r = rng->Uniform() * total;
    island = static_cast<int32_t>(m.island_area.size()) - 1;
    for (size_t i = 0; i < m.island_area.size(); ++i) {
      if (r < m.island_area[i]) {
        island = static_cast<int32_t>(i);
        break;
      }
      r -= m.island_area[i];
    }
  }
  if (island < 0 || island >= mesh_->num_islands() || !(m.island_area[island] > 0)) return out;
  const auto& cumulative = m.island_cumulative_area[island];
  const double r = rng->Uniform() * cumulative.back();
  const size_t k = std::min<size_t>(
      std::upper_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin(),
      cumulative.size() - 1);
  poly = m.island_polys[island][k];

  // A triangle of the polygon's fan by area, then a uniform point in it.
  const dtMeshTile* tile = m.tile;
  const dtPoly& p = tile->polys[poly];
  const float* a = &tile->verts[p.verts[0] * 3];
  double target = rng->Uniform() * m.poly_area[poly];
  int tri = p.vertCount - 1;
  for (int j = 2; j < p.vertCount; ++j) {
    const float* b = &tile->verts[p.verts[j - 1] * 3];
    const float* c = &tile->verts[p.verts[j] * 3];
    const double area =
        std::abs((b[0] - a[0]) * (c[2] - a[2]) - (c[0] - a[0]) * (b[2] - a[2])) / 2.0;
    if (target < area) {
      tri = j;
      break;
    }
    target -= area;
  }
  const float* b = &tile->verts[p.verts[tri - 1] * 3];
  const float* c = &tile->verts[p.verts[tri] * 3];
  double s = rng->Uniform(), t = rng->Uniform();
  if (s + t > 1) {
    s = 1 - s;
    t = 1 - t;
  }
  float pt[3];
  for (int i = 0; i < 3; ++i) {
    pt[i] = static_cast<float>(a[i] + s * (b[i] - a[i]) + t * (c[i] - a[i]));
  }
  const dtPolyRef ref = static_cast<dtPolyRef>(m.RefOf(poly));
  float h = 0;
  if (dtStatusSucceed(impl_->query->getPolyHeight(ref, pt, &h))) {
    pt[1] = h;
  } else {
    float closest[3];
    impl_->query->closestPointOnPoly(ref, pt, closest, nullptr);
    dtVcopy(pt, closest);
  }
  out.position = {pt[0], pt[1], pt[2]};
  out.poly = ref;
  out.island = island;
  return out;
}

NavQuery::Move NavQuery::MoveAlongSurface(const NavPoint& start, const Vec3f& target) {
  BUDVLN_CHECK(start.valid());
  Move move;
  float result[3];
  dtPolyRef visited[kMaxVisited];
  int nvisited = 0;
  const dtStatus s = impl_->query->moveAlongSurface(
      static_cast<dtPolyRef>(start.poly), start.position.data(), target.data(), &impl_->filter,
      result, visited, &nvisited, kMaxVisited);
  if (dtStatusFailed(s) || nvisited == 0) {
    move.end = start;
    move.collided = true;
    return move;
  }
  const dtPolyRef end_poly = visited[nvisited - 1];
  float h = 0;
  if (dtStatusSucceed(impl_->query->getPolyHeight(end_poly, result, &h))) result[1] = h;
  move.end.position = {result[0], result[1], result[2]};
  move.end.poly = end_poly;
  move.end.island = start.island;
  const float moved = dtVdistSqr(result, start.position.data());
  const float commanded = dtVdistSqr(target.data(), start.position.data());
  move.collided = moved + kCollisionEpsilon < commanded;
  return move;
}

}  // namespace budvln::env
