// Navmesh files on arbitrary bytes; the first byte picks the format, the
// rest is the file:
//   0  budvln's navmesh cache (env/navmesh.h, <scene>.navmesh): TryLoad
//      returns null (a missing, stale or corrupt cache, rebuilt by its
//      caller) or a mesh. The key it is checked against is taken from the
//      input itself, so the fuzzer reaches the tile.
//   1  habitat-sim's .navmesh (env/habitat_navmesh.h): an Error naming the
//      file, or a mesh.
// Neither may crash, whatever the tile data claims (env/detour_tile.h
// checks it before Detour reads it). Seeds: a generated scene's cache, and
// habitat's test navmeshes when BUDVLN_REAL_DATA is set (scripts/fuzz).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/error.h"
#include "env/navmesh.h"
#include "fuzz_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const std::string path = budvln::fuzz::ScratchPath("scene.navmesh");
  budvln::fuzz::WriteScratch(path, data + 1, size - 1);
  std::shared_ptr<const budvln::env::NavMesh> mesh;
  if (data[0] % 2 == 0) {
    uint64_t key = 0;
    if (size >= 17) std::memcpy(&key, data + 1 + 8, sizeof(key));  // magic, version, key
    mesh = budvln::env::NavMesh::TryLoad(path, key, budvln::env::NavMeshConfig{});
  } else {
    try {
      mesh = budvln::env::NavMesh::LoadHabitat(path, budvln::env::NavMeshConfig{});
    } catch (const budvln::Error& e) {
      if (std::string(e.what()).find('\n') != std::string::npos) std::abort();
    }
  }
  if (mesh) (void)mesh->Polygons();  // a mesh that loads can be walked
  return 0;
}
