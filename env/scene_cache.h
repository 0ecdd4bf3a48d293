// SceneCache: every scene loaded once, with its navmesh, and shared by id.
//
//   Get("gen/house_003/house_003.glb")
//     -> <scenes_dir>/gen/house_003/house_003.glb (+ .semantic.json)
//     -> navmesh from <scenes_dir>/gen/house_003/house_003.navmesh: habitat-sim's
//        file, or our cache, or built and written there (NavMeshOf,
//        env.navmesh.source)
//     -> one shared, immutable LoadedScene for every later caller
//
// Thread safety: Get() and Insert() may be called from any thread;
// concurrent Get() calls for the same id wait for one load, and calls for
// other ids do not wait for it. The returned LoadedScene is immutable and
// safe to read from any thread; it stays alive while any caller holds it.
// Errors: Get() throws budvln::Error naming the file when the scene cannot
// be loaded or has no navmesh; a failed load is not cached (a later Get()
// retries).
#pragma once

#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "env/env_config.h"
#include "env/navmesh.h"
#include "env/scene.h"
#include "env/scene_frame.h"

namespace budvln::env {

// The navmesh of `scene` (loaded from `glb_path`) by env.navmesh.source:
// habitat-sim's `<stem>.navmesh` beside it (auto, when that file is one;
// habitat, which requires it), else built and cached in that name (our own
// format, told apart by its magic); with a habitat file there, `build`
// builds without caching. Throws Error naming the file.
std::shared_ptr<const NavMesh> NavMeshOf(const Scene& scene, const std::string& glb_path,
                                         const NavMeshConfig& config);

struct LoadedScene {
  std::string scene_id;  // the key it was loaded under (a dataset's scene_id)
  std::string path;      // the .glb it came from ("" if inserted from memory)
  Scene scene;
  std::shared_ptr<const NavMesh> navmesh;
};

class SceneCache {
 public:
  // `frame`: env.scene_frame's rule for the scene files (scene_frame.h).
  SceneCache(std::string scenes_dir, NavMeshConfig navmesh_config,
             SceneFrame frame = SceneFrame::kHabitat);

  // The scene `scene_id` (a path relative to scenes_dir), loaded on first use.
  std::shared_ptr<const LoadedScene> Get(const std::string& scene_id);

  // Adds a scene built in memory under `scene_id` (its navmesh is built, not
  // cached on disk) and returns it; replaces an earlier entry of that id.
  std::shared_ptr<const LoadedScene> Insert(const std::string& scene_id, Scene scene);

  // Number of scenes loaded or loading.
  size_t size() const;
  const std::string& scenes_dir() const { return scenes_dir_; }

 private:
  using Entry = std::shared_future<std::shared_ptr<const LoadedScene>>;

  const std::string scenes_dir_;
  const NavMeshConfig navmesh_config_;
  const SceneFrame frame_;
  mutable std::mutex mu_;
  std::map<std::string, Entry> entries_;  // guarded by mu_
};

}  // namespace budvln::env
