#include "env/scene_cache.h"

#include <exception>
#include <filesystem>
#include <utility>

#include "core/error.h"
#include "env/habitat_navmesh.h"
#include "env/scene_io.h"

namespace budvln::env {

std::shared_ptr<const NavMesh> NavMeshOf(const Scene& scene, const std::string& glb_path,
                                         const NavMeshConfig& config) {
  const std::string path = NavMeshPathFor(glb_path);
  const bool habitat = IsHabitatNavMeshFile(path);
  if (config.source == "habitat") {
    if (!habitat) {
      Fail("{}: env.navmesh.source is 'habitat' but this is {}", path,
           std::filesystem::exists(path) ? "not a habitat-sim .navmesh" : "missing");
    }
    return NavMesh::LoadHabitat(path, config);
  }
  if (habitat && config.source == "auto") return NavMesh::LoadHabitat(path, config);
  // A habitat file is never overwritten by our cache: built, not cached.
  if (habitat) return NavMesh::Build(scene, config);
  return NavMesh::LoadOrBuild(scene, config, path);
}

SceneCache::SceneCache(std::string scenes_dir, NavMeshConfig navmesh_config, SceneFrame frame)
    : scenes_dir_(std::move(scenes_dir)),
      navmesh_config_(std::move(navmesh_config)),
      frame_(frame) {}

std::shared_ptr<const LoadedScene> SceneCache::Get(const std::string& scene_id) {
  std::promise<std::shared_ptr<const LoadedScene>> promise;
  Entry entry;
  bool load = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = entries_.find(scene_id);
    if (it != entries_.end()) {
      entry = it->second;
    } else {
      entry = promise.get_future().share();
      entries_.emplace(scene_id, entry);
      load = true;
    }
  }
  if (!load) return entry.get();  // waits; rethrows the loader's Error
  try {
    auto loaded = std::make_shared<LoadedScene>();
    loaded->scene_id = scene_id;
    loaded->path = (std::filesystem::path(scenes_dir_) / scene_id).string();
    loaded->scene = LoadScene(loaded->path, frame_);
    loaded->navmesh = NavMeshOf(loaded->scene, loaded->path, navmesh_config_);
    promise.set_value(std::move(loaded));
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      entries_.erase(scene_id);
    }
    promise.set_exception(std::current_exception());
  }
  return entry.get();
}

std::shared_ptr<const LoadedScene> SceneCache::Insert(const std::string& scene_id, Scene scene) {
  auto loaded = std::make_shared<LoadedScene>();
  loaded->scene_id = scene_id;
  loaded->navmesh = NavMesh::Build(scene, navmesh_config_);
  loaded->scene = std::move(scene);
  std::promise<std::shared_ptr<const LoadedScene>> promise;
  promise.set_value(loaded);
  std::lock_guard<std::mutex> lock(mu_);
  entries_[scene_id] = promise.get_future().share();
  return loaded;
}

size_t SceneCache::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return entries_.size();
}

}  // namespace budvln::env
