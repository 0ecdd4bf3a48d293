// NavMesh::Build: the Recast pipeline (voxelise, filter, erode by the agent
// radius, regions, contours, polygons, detail mesh), then one Detour tile.
#include <DetourAlloc.h>
#include <DetourNavMeshBuilder.h>
#include <Recast.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "core/error.h"
#include "env/navmesh.h"
#include "env/navmesh_impl.h"

namespace budvln::env {
namespace {

// Detour stores polygon vertex indices as 16-bit values.
constexpr int kMaxTileVertices = 0xffff;

struct RecastDeleter {
  void operator()(rcHeightfield* p) const { rcFreeHeightField(p); }
  void operator()(rcCompactHeightfield* p) const { rcFreeCompactHeightfield(p); }
  void operator()(rcContourSet* p) const { rcFreeContourSet(p); }
  void operator()(rcPolyMesh* p) const { rcFreePolyMesh(p); }
  void operator()(rcPolyMeshDetail* p) const { rcFreePolyMeshDetail(p); }
};
template <typename T>
using RcPtr = std::unique_ptr<T, RecastDeleter>;

// The rcConfig of habitat-sim's navmesh settings.
rcConfig MakeRecastConfig(const NavMeshConfig& c, const float* bmin, const float* bmax) {
  rcConfig cfg;
  std::memset(&cfg, 0, sizeof(cfg));
  cfg.cs = static_cast<float>(c.cell_size_m);
  cfg.ch = static_cast<float>(c.cell_height_m);
  cfg.walkableSlopeAngle = static_cast<float>(c.agent_max_slope_deg);
  cfg.walkableHeight = static_cast<int>(std::ceil(c.agent_height_m / c.cell_height_m));
  cfg.walkableClimb = static_cast<int>(std::floor(c.agent_max_climb_m / c.cell_height_m));
  cfg.walkableRadius = static_cast<int>(std::ceil(c.agent_radius_m / c.cell_size_m));
  cfg.maxEdgeLen = static_cast<int>(c.edge_max_len_m / c.cell_size_m);
  cfg.maxSimplificationError = static_cast<float>(c.edge_max_error);
  cfg.minRegionArea = static_cast<int>(c.region_min_size * c.region_min_size);
  cfg.mergeRegionArea = static_cast<int>(c.region_merge_size * c.region_merge_size);
  cfg.maxVertsPerPoly = c.verts_per_poly;
  // As in Recast's demo and habitat-sim: sample distances below one cell
  // disable detail sampling.
  constexpr double kMinDetailSampleCells = 0.9;
  cfg.detailSampleDist = c.detail_sample_dist < kMinDetailSampleCells
                             ? 0.f
                             : static_cast<float>(c.cell_size_m * c.detail_sample_dist);
  cfg.detailSampleMaxError = static_cast<float>(c.cell_height_m * c.detail_sample_max_error);
  rcVcopy(cfg.bmin, bmin);
  rcVcopy(cfg.bmax, bmax);
  rcCalcGridSize(cfg.bmin, cfg.bmax, cfg.cs, &cfg.width, &cfg.height);
  return cfg;
}

}  // namespace

std::shared_ptr<const NavMesh> NavMesh::Build(const Scene& scene, const NavMeshConfig& config) {
  const std::string& id = scene.id;
  if (scene.vertices.empty() || scene.triangles.empty()) {
    Fail("navmesh of scene '{}': the scene has no triangles", id);
  }
  if (config.verts_per_poly > DT_VERTS_PER_POLYGON) {
    Fail("navmesh of scene '{}': env.navmesh.verts_per_poly {} exceeds {}", id,
         config.verts_per_poly, DT_VERTS_PER_POLYGON);
  }
  const int nv = static_cast<int>(scene.vertices.size());
  const int nt = static_cast<int>(scene.triangles.size());
  std::vector<int> tris(static_cast<size_t>(nt) * 3);
  for (int t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = scene.triangles[t][k];
      if (v >= scene.vertices.size()) {
        Fail("navmesh of scene '{}': triangle {} refers to vertex {} of {}", id, t, v, nv);
      }
      tris[static_cast<size_t>(t) * 3 + k] = static_cast<int>(v);
    }
  }
  const float* verts = scene.vertices[0].data();
  float bmin[3], bmax[3];
  rcCalcBounds(verts, nv, bmin, bmax);
  rcConfig cfg = MakeRecastConfig(config, bmin, bmax);

  rcContext ctx(/*state=*/false);
  auto fail = [&](const char* step) -> void {
    Fail("navmesh of scene '{}': Recast {} failed (grid {}x{})", id, step, cfg.width, cfg.height);
  };
  RcPtr<rcHeightfield> solid(rcAllocHeightfield());
  if (!solid || !rcCreateHeightfield(&ctx, *solid, cfg.width, cfg.height, cfg.bmin, cfg.bmax,
                                     cfg.cs, cfg.ch)) {
    fail("rcCreateHeightfield");
  }
  std::vector<unsigned char> areas(static_cast<size_t>(nt), RC_NULL_AREA);
  rcMarkWalkableTriangles(&ctx, cfg.walkableSlopeAngle, verts, nv, tris.data(), nt, areas.data());
  if (!rcRasterizeTriangles(&ctx, verts, nv, tris.data(), areas.data(), nt, *solid,
                            cfg.walkableClimb)) {
    fail("rcRasterizeTriangles");
  }
  rcFilterLowHangingWalkableObstacles(&ctx, cfg.walkableClimb, *solid);
  rcFilterLedgeSpans(&ctx, cfg.walkableHeight, cfg.walkableClimb, *solid);
  rcFilterWalkableLowHeightSpans(&ctx, cfg.walkableHeight, *solid);

  RcPtr<rcCompactHeightfield> chf(rcAllocCompactHeightfield());
  if (!chf ||
      !rcBuildCompactHeightfield(&ctx, cfg.walkableHeight, cfg.walkableClimb, *solid, *chf)) {
    fail("rcBuildCompactHeightfield");
  }
  solid.reset();
  if (!rcErodeWalkableArea(&ctx, cfg.walkableRadius, *chf)) fail("rcErodeWalkableArea");
  if (!rcBuildDistanceField(&ctx, *chf)) fail("rcBuildDistanceField");
  if (!rcBuildRegions(&ctx, *chf, /*borderSize=*/0, cfg.minRegionArea, cfg.mergeRegionArea)) {
    fail("rcBuildRegions");
  }
  RcPtr<rcContourSet> cset(rcAllocContourSet());
  if (!cset || !rcBuildContours(&ctx, *chf, cfg.maxSimplificationError, cfg.maxEdgeLen, *cset)) {
    fail("rcBuildContours");
  }
  RcPtr<rcPolyMesh> pmesh(rcAllocPolyMesh());
  if (!pmesh || !rcBuildPolyMesh(&ctx, *cset, cfg.maxVertsPerPoly, *pmesh)) {
    fail("rcBuildPolyMesh");
  }
  RcPtr<rcPolyMeshDetail> dmesh(rcAllocPolyMeshDetail());
  if (!dmesh || !rcBuildPolyMeshDetail(&ctx, *pmesh, *chf, cfg.detailSampleDist,
                                       cfg.detailSampleMaxError, *dmesh)) {
    fail("rcBuildPolyMeshDetail");
  }
  if (pmesh->npolys == 0) Fail("navmesh of scene '{}': the scene has no walkable surface", id);
  if (pmesh->nverts >= kMaxTileVertices) {
    Fail("navmesh of scene '{}': {} navmesh vertices exceed the single-tile limit {}", id,
         pmesh->nverts, kMaxTileVertices);
  }
  for (int i = 0; i < pmesh->npolys; ++i) {
    pmesh->flags[i] = pmesh->areas[i] == RC_WALKABLE_AREA ? kWalkableFlag : 0;
  }

  dtNavMeshCreateParams params;
  std::memset(&params, 0, sizeof(params));
  params.verts = pmesh->verts;
  params.vertCount = pmesh->nverts;
  params.polys = pmesh->polys;
  params.polyAreas = pmesh->areas;
  params.polyFlags = pmesh->flags;
  params.polyCount = pmesh->npolys;
  params.nvp = pmesh->nvp;
  params.detailMeshes = dmesh->meshes;
  params.detailVerts = dmesh->verts;
  params.detailVertsCount = dmesh->nverts;
  params.detailTris = dmesh->tris;
  params.detailTriCount = dmesh->ntris;
  params.walkableHeight = static_cast<float>(config.agent_height_m);
  params.walkableRadius = static_cast<float>(config.agent_radius_m);
  params.walkableClimb = static_cast<float>(config.agent_max_climb_m);
  rcVcopy(params.bmin, pmesh->bmin);
  rcVcopy(params.bmax, pmesh->bmax);
  params.cs = cfg.cs;
  params.ch = cfg.ch;
  params.buildBvTree = true;
  unsigned char* data = nullptr;
  int size = 0;
  if (!dtCreateNavMeshData(&params, &data, &size)) fail("dtCreateNavMeshData");
  std::vector<uint8_t> bytes(data, data + size);
  dtFree(data);
  return FromTileData(std::move(bytes), CacheKey(scene, config), config, "scene '" + id + "'");
}

}  // namespace budvln::env
