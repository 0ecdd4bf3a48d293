#include "env/detour_tile.h"

#include <DetourCommon.h>
#include <DetourNavMesh.h>
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace budvln::env {

namespace {

bool Finite(const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

}  // namespace

std::string ValidateDetourTile(const uint8_t* data, size_t size) {
  if (size < sizeof(dtMeshHeader)) {
    return fmt::format("{} bytes, shorter than a tile header ({})", size, sizeof(dtMeshHeader));
  }
  dtMeshHeader h;
  std::memcpy(&h, data, sizeof(h));
  if (h.magic != DT_NAVMESH_MAGIC) return "not Detour tile data (wrong magic)";
  if (h.version != DT_NAVMESH_VERSION) {
    return fmt::format("Detour tile version {}, this build reads {}", h.version,
                       DT_NAVMESH_VERSION);
  }
  const int counts[] = {h.polyCount,       h.vertCount,       h.maxLinkCount,
                        h.detailMeshCount, h.detailVertCount, h.detailTriCount,
                        h.bvNodeCount,     h.offMeshConCount, h.offMeshBase};
  for (int c : counts) {
    if (c < 0 || c > (1 << 24)) return "a count in the tile header is negative or absurd";
  }
  if (h.polyCount < 1 || h.vertCount < 3) return "a tile without polygons";
  if (h.maxLinkCount < 1) return "a tile without room for links";
  if (h.offMeshBase > h.polyCount || h.offMeshBase + h.offMeshConCount > h.polyCount) {
    return "off-mesh connections beyond the polygons";
  }
  if (!Finite(h.bmin, 3) || !Finite(h.bmax, 3) || !std::isfinite(h.bvQuantFactor)) {
    return "non-finite tile bounds";
  }
  // The sections, in Detour's order, each padded to 4 bytes.
  const size_t sections[] = {
      static_cast<size_t>(dtAlign4(sizeof(dtMeshHeader))),
      static_cast<size_t>(dtAlign4(sizeof(float) * 3 * h.vertCount)),
      static_cast<size_t>(dtAlign4(sizeof(dtPoly) * h.polyCount)),
      static_cast<size_t>(dtAlign4(sizeof(dtLink) * h.maxLinkCount)),
      static_cast<size_t>(dtAlign4(sizeof(dtPolyDetail) * h.detailMeshCount)),
      static_cast<size_t>(dtAlign4(sizeof(float) * 3 * h.detailVertCount)),
      static_cast<size_t>(dtAlign4(sizeof(unsigned char) * 4 * h.detailTriCount)),
      static_cast<size_t>(dtAlign4(sizeof(dtBVNode) * h.bvNodeCount)),
      static_cast<size_t>(dtAlign4(sizeof(dtOffMeshConnection) * h.offMeshConCount))};
  size_t offsets[9], total = 0;
  for (int i = 0; i < 9; ++i) {
    offsets[i] = total;
    total += sections[i];
  }
  if (total != size) {
    return fmt::format("the header's counts make {} bytes of tile, the data has {}", total, size);
  }
  // Copies, so nothing below reads misaligned data.
  auto section = [&](int i, auto* out, size_t n) {
    if (n > 0) std::memcpy(out, data + offsets[i], n * sizeof(*out));
  };
  std::vector<float> verts(3 * static_cast<size_t>(h.vertCount));
  section(1, verts.data(), verts.size());
  if (!Finite(verts.data(), static_cast<int>(verts.size()))) return "a non-finite vertex";
  std::vector<dtPoly> polys(static_cast<size_t>(h.polyCount));
  section(2, polys.data(), polys.size());
  std::vector<dtPolyDetail> details(static_cast<size_t>(h.detailMeshCount));
  section(4, details.data(), details.size());
  std::vector<float> detail_verts(3 * static_cast<size_t>(h.detailVertCount));
  section(5, detail_verts.data(), detail_verts.size());
  if (!Finite(detail_verts.data(), static_cast<int>(detail_verts.size()))) {
    return "a non-finite detail vertex";
  }
  std::vector<unsigned char> detail_tris(4 * static_cast<size_t>(h.detailTriCount));
  section(6, detail_tris.data(), detail_tris.size());
  if (h.detailMeshCount < h.offMeshBase) return "fewer detail meshes than ground polygons";
  for (int p = 0; p < h.polyCount; ++p) {
    const dtPoly& poly = polys[p];
    const bool ground = p < h.offMeshBase;
    if (poly.getType() != (ground ? DT_POLYTYPE_GROUND : DT_POLYTYPE_OFFMESH_CONNECTION)) {
      return fmt::format("polygon {}: of the wrong type for its place", p);
    }
    const int nv = poly.vertCount;
    if (nv < (ground ? 3 : 2) || nv > DT_VERTS_PER_POLYGON) {
      return fmt::format("polygon {}: {} vertices", p, nv);
    }
    for (int j = 0; j < nv; ++j) {
      if (poly.verts[j] >= h.vertCount) {
        return fmt::format("polygon {}: vertex {} is beyond the tile's {} vertices", p,
                           poly.verts[j], h.vertCount);
      }
      const uint16_t nei = poly.neis[j];
      if (nei != 0 && (nei & DT_EXT_LINK) == 0 && nei - 1 >= h.polyCount) {
        return fmt::format("polygon {}: neighbour {} is beyond the tile's {} polygons", p, nei - 1,
                           h.polyCount);
      }
    }
    if (!ground) continue;
    const dtPolyDetail& d = details[p];
    if (size_t{d.vertBase} + d.vertCount > static_cast<size_t>(h.detailVertCount) ||
        size_t{d.triBase} + d.triCount > static_cast<size_t>(h.detailTriCount)) {
      return fmt::format("polygon {}: its detail mesh lies beyond the detail arrays", p);
    }
    for (int t = 0; t < d.triCount; ++t) {
      const unsigned char* tri = &detail_tris[4 * (size_t{d.triBase} + t)];
      for (int k = 0; k < 3; ++k) {
        if (tri[k] >= nv + d.vertCount) {
          return fmt::format("polygon {}: a detail triangle names vertex {} of {}", p, tri[k],
                             nv + d.vertCount);
        }
      }
    }
  }
  std::vector<dtBVNode> tree(static_cast<size_t>(h.bvNodeCount));
  section(7, tree.data(), tree.size());
  for (int n = 0; n < h.bvNodeCount; ++n) {
    const int i = tree[n].i;
    if (i >= 0 ? i >= h.polyCount : -static_cast<int64_t>(i) > h.bvNodeCount - n) {
      return fmt::format("bounding-volume node {}: index {} out of range", n, i);
    }
  }
  std::vector<dtOffMeshConnection> cons(static_cast<size_t>(h.offMeshConCount));
  section(8, cons.data(), cons.size());
  for (int c = 0; c < h.offMeshConCount; ++c) {
    if (cons[c].poly < h.offMeshBase || cons[c].poly >= h.polyCount) {
      return fmt::format("off-mesh connection {}: polygon {} is not an off-mesh polygon", c,
                         cons[c].poly);
    }
    if (!Finite(cons[c].pos, 6) || !std::isfinite(cons[c].rad)) {
      return fmt::format("off-mesh connection {}: non-finite", c);
    }
  }
  return "";
}

}  // namespace budvln::env
