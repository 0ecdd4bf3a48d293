// Internal to env/: what a NavMesh holds. Included only by env/*.cc (it pulls
// in Detour); nothing here is part of the public contract.
#pragma once

#include <DetourNavMesh.h>

#include <cstdint>
#include <vector>

#include "env/navmesh.h"

namespace budvln::env {

// Polygons pass the query filter iff they carry this flag (every walkable
// polygon does).
inline constexpr uint16_t kWalkableFlag = 0x01;  // Detour's flags are unsigned short

struct NavMesh::Impl {
  ~Impl();

  dtNavMesh* mesh = nullptr;  // owns the tile data (DT_TILE_FREE_DATA)
  const dtMeshTile* tile = nullptr;
  std::vector<uint8_t> tile_copy;  // the serialised tile, kept for Save()
  uint64_t key = 0;
  NavMeshConfig config;
  // Per polygon index within the tile.
  std::vector<int32_t> poly_island;
  std::vector<double> poly_area;
  // Per island: its polygons and their cumulative areas (for area-weighted
  // random points), and its total area.
  std::vector<std::vector<int32_t>> island_polys;
  std::vector<std::vector<double>> island_cumulative_area;
  std::vector<double> island_area;
  int32_t largest_island = kNoIsland;

  // Polygon index of a ref of this mesh, or -1.
  int PolyIndex(PolyRef ref) const;
  PolyRef RefOf(int index) const;
};

}  // namespace budvln::env
