// NavMesh: the walkable surface of a scene, built with Recast from the scene's
// triangles using habitat-sim's parameters (NavMeshConfig), stored as one
// Detour tile, with its connected components ("islands") precomputed.
//
// A NavMesh is immutable after construction and shared (std::shared_ptr) by
// every env and thread that uses the scene. Queries go through a NavQuery
// (nav_query.h), one per thread, because Detour's query object keeps scratch
// state. Recast and Detour types never appear in this header.
//
// Cache: LoadOrBuild() keeps the built mesh in a file next to the scene
// (`<scene>.navmesh`), keyed by a hash of the scene geometry and the build
// parameters, so a changed scene or config rebuilds it.
//
// Thread safety: all const member functions may be called from any thread.
// Errors: Build() throws budvln::Error naming the scene when Recast fails or
// the scene has no walkable surface; a missing, stale or corrupt cache file
// is not an error (the mesh is rebuilt), a failed cache write is a warning.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "env/env_config.h"
#include "env/scene.h"

namespace budvln::env {

// A Detour polygon reference, widened so this header needs no Detour types.
using PolyRef = uint64_t;
inline constexpr PolyRef kNoPoly = 0;
inline constexpr int32_t kNoIsland = -1;

// A point on the navmesh: its position, polygon and island.
struct NavPoint {
  Vec3f position{};
  PolyRef poly = kNoPoly;
  int32_t island = kNoIsland;
  bool valid() const { return poly != kNoPoly; }
  bool operator==(const NavPoint& o) const {
    return position == o.position && poly == o.poly && island == o.island;
  }
};

class NavMesh {
 public:
  // Builds the navmesh of `scene`. Throws Error (see above).
  static std::shared_ptr<const NavMesh> Build(const Scene& scene, const NavMeshConfig& config);

  // Loads `cache_path` if it holds the mesh of this scene and config, else
  // builds it and writes it there (atomically: a temporary file, then rename).
  static std::shared_ptr<const NavMesh> LoadOrBuild(const Scene& scene, const NavMeshConfig& config,
                                                    const std::string& cache_path);

  // The mesh cached in `path` when it holds a valid mesh of `key` (its tile
  // checked before Detour reads it), else null: a missing, stale or corrupt
  // cache throws nothing. LoadOrBuild's first step; public for tools and
  // the fuzz target.
  static std::shared_ptr<const NavMesh> TryLoad(const std::string& path, uint64_t key,
                                                const NavMeshConfig& config);

  // The cache key of (scene geometry, config): what LoadOrBuild compares.
  static uint64_t CacheKey(const Scene& scene, const NavMeshConfig& config);

  // Writes the mesh with its key. Throws Error naming the path on failure.
  void Save(const std::string& path) const;

  // A habitat-sim .navmesh file (env/habitat_navmesh.h), its islands found
  // again, with the build settings the file records (version 2) or else
  // `config`. Throws Error naming the file and what is wrong.
  static std::shared_ptr<const NavMesh> LoadHabitat(const std::string& path,
                                                    const NavMeshConfig& config);
  // Writes the mesh as habitat-sim's .navmesh (version 2), atomically.
  // Throws Error naming the path on failure.
  void SaveHabitat(const std::string& path) const;

  ~NavMesh();
  NavMesh(const NavMesh&) = delete;
  NavMesh& operator=(const NavMesh&) = delete;

  uint64_t key() const;
  const NavMeshConfig& config() const;
  int num_polygons() const;
  int num_islands() const;
  // Island of a polygon of this mesh, kNoIsland for kNoPoly or a foreign ref.
  int32_t island(PolyRef poly) const;
  // Walkable area of an island (m^2, measured in the XZ plane).
  double island_area(int32_t island) const;
  // The island with the largest area (kNoIsland if the mesh is empty).
  int32_t largest_island() const;
  // The polygon outlines (vertex positions, in order), for drawing.
  std::vector<std::vector<Vec3f>> Polygons() const;
  // The island of each polygon of Polygons(), in the same order.
  std::vector<int32_t> PolygonIslands() const;

  // The implementation (Detour objects); opaque outside env/.
  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  explicit NavMesh(std::unique_ptr<Impl> impl);
  static std::shared_ptr<const NavMesh> FromTileData(std::vector<uint8_t> data, uint64_t key,
                                                     const NavMeshConfig& config,
                                                     const std::string& what);

  std::unique_ptr<Impl> impl_;
};

}  // namespace budvln::env
