// habitat-sim's .navmesh files (its PathFinder saves and loads them), read
// and written so that a scene's geodesic distances are those its episodes
// were made with. Little-endian, no checksum:
//
//   set header, 40 bytes: int32 magic 'MSET' (0x4D534554, "TESM" on disk),
//     int32 version (1 or 2), int32 tile count, then Detour's navmesh
//     parameters: float origin[3], tile width, tile height, int32 max tiles,
//     int32 max polygons
//   version 2 only, 56 bytes: the build settings, 13 floats (cell size, cell
//     height, agent height, agent radius, agent max climb, agent max slope
//     in degrees, region min size, region merge size, edge max length, edge
//     max error, vertices per polygon, detail sample distance, detail sample
//     max error) and 4 one-byte flags (filter low-hanging obstacles, ledge
//     spans, walkable low-height spans, include static objects)
//   per tile: uint32 tile ref, int32 data size, then that many bytes of
//     Detour tile data
//
// habitat builds one tile, and keeps no islands in the file (they are found
// again on load). Only single-tile files are read here.
//
// Thread safety: pure functions. Errors: a malformed file is an Error naming
// the file and what is wrong ("<file>: version 3, habitat writes 1 or 2"),
// never a crash: the tile is checked (env/detour_tile.h) before Detour
// reads it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "env/env_config.h"

namespace budvln::env {

inline constexpr int32_t kHabitatNavMeshMagic = 'M' << 24 | 'S' << 16 | 'E' << 8 | 'T';

struct HabitatNavMesh {
  int32_t version = 2;
  std::optional<NavMeshConfig> settings;  // version 2 files carry them
  std::vector<uint8_t> tile;              // the tile's Detour data
};

HabitatNavMesh ParseHabitatNavMesh(std::string_view bytes, const std::string& file);
// Whether `path` exists and starts with habitat's magic (budvln's own cache
// files, which share the `<stem>.navmesh` name, do not).
bool IsHabitatNavMeshFile(const std::string& path);
HabitatNavMesh ReadHabitatNavMesh(const std::string& path);
// A version 2 file of `tile` built with `settings` (the flags as habitat's
// defaults: the three filters on, static objects off).
std::string HabitatNavMeshBytes(const std::vector<uint8_t>& tile, const NavMeshConfig& settings);

}  // namespace budvln::env
