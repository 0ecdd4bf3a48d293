// Validation of Detour tile data (the bytes dtCreateNavMeshData makes, which
// navmesh caches and habitat-sim's .navmesh files store) before Detour sees
// them: Detour's addTile checks only the magic and version and then trusts
// every count and index, so a short or hostile tile makes it read and write
// out of bounds. Internal to env/.
//
// Thread safety: a pure function.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace budvln::env {

// "" when `data` is one whole, consistent Detour tile of this build's
// format (DT_NAVMESH_VERSION): the header's counts are non-negative and its
// sections, each padded to 4 bytes, fill exactly `size` bytes; every
// polygon has 3..6 vertices of the tile and neighbours of the tile (or
// external links); polygons before offMeshBase are ground polygons with a
// detail mesh inside the detail arrays whose triangles index their own
// vertices; the bounding-volume tree's leaves name polygons and its escape
// offsets stay in the tree; off-mesh connections name off-mesh polygons;
// coordinates are finite. Otherwise what is wrong, e.g. "polygon 12: vertex
// 7 is beyond the tile's 40 vertices".
std::string ValidateDetourTile(const uint8_t* data, size_t size);

}  // namespace budvln::env
