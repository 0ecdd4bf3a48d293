#include "env/navmesh.h"

#include <DetourAlloc.h>
#include <DetourNavMesh.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <utility>

#include "core/error.h"
#include "core/run_dir.h"
#include "env/detour_tile.h"
#include "env/habitat_navmesh.h"
#include "env/navmesh_impl.h"

namespace budvln::env {
namespace {

constexpr uint32_t kCacheMagic = 0x4d4e5642;  // "BVNM" little-endian
// Bump when the build pipeline or the file layout changes: old caches rebuild.
constexpr uint32_t kCacheVersion = 1;
constexpr uint64_t kFnvOffset = 1469598103934665603ull;
constexpr uint64_t kFnvPrime = 1099511628211ull;

void HashBytes(const void* data, size_t n, uint64_t* h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    *h ^= p[i];
    *h *= kFnvPrime;
  }
}

template <typename T>
void HashValue(const T& v, uint64_t* h) {
  HashBytes(&v, sizeof(v), h);
}

// Area of a convex polygon in the XZ plane.
double PolyAreaXz(const dtMeshTile* tile, const dtPoly& poly) {
  double area = 0;
  const float* a = &tile->verts[poly.verts[0] * 3];
  for (int j = 2; j < poly.vertCount; ++j) {
    const float* b = &tile->verts[poly.verts[j - 1] * 3];
    const float* c = &tile->verts[poly.verts[j] * 3];
    area += std::abs((b[0] - a[0]) * (c[2] - a[2]) - (c[0] - a[0]) * (b[2] - a[2])) / 2.0;
  }
  return area;
}

}  // namespace

NavMesh::Impl::~Impl() { dtFreeNavMesh(mesh); }

int NavMesh::Impl::PolyIndex(PolyRef ref) const {
  if (ref == kNoPoly || tile == nullptr) return -1;
  const PolyRef base = mesh->getPolyRefBase(tile);
  if (ref < base || ref - base >= static_cast<PolyRef>(tile->header->polyCount)) return -1;
  return static_cast<int>(ref - base);
}

PolyRef NavMesh::Impl::RefOf(int index) const {
  return mesh->getPolyRefBase(tile) | static_cast<dtPolyRef>(index);
}

NavMesh::NavMesh(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NavMesh::~NavMesh() = default;

std::shared_ptr<const NavMesh> NavMesh::FromTileData(std::vector<uint8_t> data, uint64_t key,
                                                     const NavMeshConfig& config,
                                                     const std::string& what) {
  auto impl = std::make_unique<Impl>();
  impl->key = key;
  impl->config = config;
  impl->mesh = dtAllocNavMesh();
  if (impl->mesh == nullptr) Fail("navmesh of {}: out of memory", what);
  // Detour trusts the tile's counts and indices: check them first.
  if (const std::string why = ValidateDetourTile(data.data(), data.size()); !why.empty()) {
    Fail("navmesh of {}: {}", what, why);
  }
  auto* owned = static_cast<unsigned char*>(dtAlloc(data.size(), DT_ALLOC_PERM));
  if (owned == nullptr) Fail("navmesh of {}: out of memory", what);
  std::memcpy(owned, data.data(), data.size());
  if (dtStatusFailed(impl->mesh->init(owned, static_cast<int>(data.size()), DT_TILE_FREE_DATA))) {
    dtFree(owned);
    Fail("navmesh of {}: Detour rejected the tile data", what);
  }
  impl->tile_copy = std::move(data);
  const dtNavMesh* mesh = impl->mesh;
  impl->tile = mesh->getTile(0);
  const dtMeshTile* tile = impl->tile;
  if (tile == nullptr || tile->header == nullptr) Fail("navmesh of {}: no tile", what);
  const int n = tile->header->polyCount;

  // Islands: connected components over polygon links (flood fill).
  impl->poly_island.assign(n, kNoIsland);
  impl->poly_area.assign(n, 0.0);
  std::vector<int> stack;
  for (int seed = 0; seed < n; ++seed) {
    if (impl->poly_island[seed] != kNoIsland) continue;
    if (tile->polys[seed].getType() != DT_POLYTYPE_GROUND) continue;
    const auto island = static_cast<int32_t>(impl->island_polys.size());
    impl->island_polys.emplace_back();
    impl->island_cumulative_area.emplace_back();
    impl->island_area.push_back(0);
    impl->poly_island[seed] = island;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      const double area = PolyAreaXz(tile, tile->polys[p]);
      impl->poly_area[p] = area;
      impl->island_polys[island].push_back(p);
      impl->island_area[island] += area;
      impl->island_cumulative_area[island].push_back(impl->island_area[island]);
      for (unsigned l = tile->polys[p].firstLink; l != DT_NULL_LINK; l = tile->links[l].next) {
        const int q = impl->PolyIndex(tile->links[l].ref);
        if (q >= 0 && impl->poly_island[q] == kNoIsland) {
          impl->poly_island[q] = island;
          stack.push_back(q);
        }
      }
    }
  }
  double best = -1;
  for (size_t i = 0; i < impl->island_area.size(); ++i) {
    if (impl->island_area[i] > best) {
      best = impl->island_area[i];
      impl->largest_island = static_cast<int32_t>(i);
    }
  }
  return std::shared_ptr<const NavMesh>(new NavMesh(std::move(impl)));
}

uint64_t NavMesh::CacheKey(const Scene& scene, const NavMeshConfig& c) {
  uint64_t h = kFnvOffset;
  HashValue(kCacheVersion, &h);
  HashBytes(scene.vertices.data(), scene.vertices.size() * sizeof(Vec3f), &h);
  HashBytes(scene.triangles.data(), scene.triangles.size() * sizeof(scene.triangles[0]), &h);
  for (double v :
       {c.cell_size_m, c.cell_height_m, c.agent_height_m, c.agent_radius_m, c.agent_max_climb_m,
        c.agent_max_slope_deg, c.region_min_size, c.region_merge_size, c.edge_max_len_m,
        c.edge_max_error, c.detail_sample_dist, c.detail_sample_max_error}) {
    HashValue(v, &h);
  }
  HashValue(c.verts_per_poly, &h);
  return h;
}

void NavMesh::Save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  const uint64_t size = impl_->tile_copy.size();
  out.write(reinterpret_cast<const char*>(&kCacheMagic), sizeof(kCacheMagic));
  out.write(reinterpret_cast<const char*>(&kCacheVersion), sizeof(kCacheVersion));
  out.write(reinterpret_cast<const char*>(&impl_->key), sizeof(impl_->key));
  out.write(reinterpret_cast<const char*>(&size), sizeof(size));
  out.write(reinterpret_cast<const char*>(impl_->tile_copy.data()),
            static_cast<std::streamsize>(size));
  out.close();
  if (!out) Fail("{}: cannot write the navmesh", path);
}

std::shared_ptr<const NavMesh> NavMesh::TryLoad(const std::string& path, uint64_t key,
                                                const NavMeshConfig& config) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return nullptr;
  uint32_t magic = 0, version = 0;
  uint64_t file_key = 0, size = 0;
  in.read(reinterpret_cast<char*>(&magic), sizeof(magic));
  in.read(reinterpret_cast<char*>(&version), sizeof(version));
  in.read(reinterpret_cast<char*>(&file_key), sizeof(file_key));
  in.read(reinterpret_cast<char*>(&size), sizeof(size));
  if (!in || magic != kCacheMagic || version != kCacheVersion || file_key != key) return nullptr;
  const auto remaining = std::filesystem::file_size(path) - static_cast<uint64_t>(in.tellg());
  if (size == 0 || size != remaining) return nullptr;
  std::vector<uint8_t> data(size);
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size));
  if (!in) return nullptr;
  try {
    return FromTileData(std::move(data), key, config, path);
  } catch (const Error&) {
    return nullptr;  // a corrupt cache is rebuilt
  }
}

std::shared_ptr<const NavMesh> NavMesh::LoadOrBuild(const Scene& scene, const NavMeshConfig& config,
                                                    const std::string& cache_path) {
  const uint64_t key = CacheKey(scene, config);
  if (auto cached = TryLoad(cache_path, key, config)) return cached;
  auto built = Build(scene, config);
  const std::string tmp = cache_path + ".tmp" + std::to_string(::getpid());
  try {
    built->Save(tmp);
    std::filesystem::rename(tmp, cache_path);
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    spdlog::warn("{}: navmesh cache not written ({})", cache_path, e.what());
  }
  return built;
}

std::shared_ptr<const NavMesh> NavMesh::LoadHabitat(const std::string& path,
                                                    const NavMeshConfig& config) {
  HabitatNavMesh file = ReadHabitatNavMesh(path);
  return FromTileData(std::move(file.tile), /*key=*/0, file.settings.value_or(config), path);
}

void NavMesh::SaveHabitat(const std::string& path) const {
  WriteFileAtomic(path, HabitatNavMeshBytes(impl_->tile_copy, impl_->config));
}

uint64_t NavMesh::key() const { return impl_->key; }
const NavMeshConfig& NavMesh::config() const { return impl_->config; }
int NavMesh::num_polygons() const { return impl_->tile->header->polyCount; }
int NavMesh::num_islands() const { return static_cast<int>(impl_->island_area.size()); }
int32_t NavMesh::largest_island() const { return impl_->largest_island; }

int32_t NavMesh::island(PolyRef poly) const {
  const int i = impl_->PolyIndex(poly);
  return i < 0 ? kNoIsland : impl_->poly_island[i];
}

double NavMesh::island_area(int32_t island) const {
  if (island < 0 || island >= num_islands()) return 0;
  return impl_->island_area[island];
}

std::vector<std::vector<Vec3f>> NavMesh::Polygons() const {
  const dtMeshTile* tile = impl_->tile;
  std::vector<std::vector<Vec3f>> out;
  for (int i = 0; i < tile->header->polyCount; ++i) {
    const dtPoly& poly = tile->polys[i];
    if (poly.getType() != DT_POLYTYPE_GROUND) continue;
    auto& outline = out.emplace_back();
    for (int j = 0; j < poly.vertCount; ++j) {
      const float* v = &tile->verts[poly.verts[j] * 3];
      outline.push_back({v[0], v[1], v[2]});
    }
  }
  return out;
}

std::vector<int32_t> NavMesh::PolygonIslands() const {
  const dtMeshTile* tile = impl_->tile;
  std::vector<int32_t> out;
  for (int i = 0; i < tile->header->polyCount; ++i) {
    if (tile->polys[i].getType() == DT_POLYTYPE_GROUND) out.push_back(impl_->poly_island[i]);
  }
  return out;
}

}  // namespace budvln::env
