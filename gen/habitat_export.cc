#include "gen/habitat_export.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/run_dir.h"
#include "core/tsan.h"
#include "env/dataset.h"
#include "env/navmesh.h"
#include "env/scene_cache.h"
#include "env/scene_frame.h"
#include "env/scene_io.h"

namespace budvln::env::gen {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

const char kZUpSource[] = "habitat export (Z up)";
int tsan_sync = 0;

// The scene id's folders and file name; Error unless it is a relative path
// "<top>/.../<stem>.glb" without "." or ".." parts.
std::vector<std::string> CheckedParts(const std::string& scene_id, const std::string& where) {
  const fs::path p(scene_id);
  std::vector<std::string> parts;
  for (const fs::path& part : p) parts.push_back(part.string());
  const bool dotted = std::any_of(parts.begin(), parts.end(), [](const std::string& s) {
    return s == "." || s == ".." || s.empty();
  });
  if (p.is_absolute() || dotted || parts.size() < 2 || p.extension() != ".glb") {
    Fail(
        "{}: scene_id '{}' is not a relative '<dataset>/.../<scene>.glb' path, which habitat's "
        "layout needs",
        where, scene_id);
  }
  return parts;
}

ordered_json Vec(const Vec3d& v) { return ordered_json::array({v[0], v[1], v[2]}); }

// The scene dataset config of folder <top>: stage defaults for a Z-up
// stage, and where its stage configs and meshes are (globs relative to it).
std::string DatasetConfigJson(const std::set<std::string>& globs) {
  ordered_json config;
  ordered_json& stages = config["stages"];
  const StageFrame frame = ZUpFrame(kZUpSource);
  stages["default_attributes"] = {
      {"up", Vec(frame.up)}, {"front", Vec(frame.front)}, {"origin", Vec({0, 0, 0})}};
  ordered_json json_paths = ordered_json::array(), glb_paths = ordered_json::array();
  for (const std::string& g : globs) {
    json_paths.push_back(g + ".stage_config.json");
    glb_paths.push_back(g + ".glb");
  }
  stages["paths"] = {{".json", json_paths}, {".glb", glb_paths}};
  return config.dump(2) + "\n";
}

std::string StageConfigJson(const std::string& glb_name) {
  const StageFrame frame = ZUpFrame(kZUpSource);
  const ordered_json config = {
      {"render_asset", glb_name}, {"up", Vec(frame.up)}, {"front", Vec(frame.front)}};
  return config.dump(2) + "\n";
}

// One file the export writes: where (relative to OUT), and for the episode
// files the input to copy.
struct Target {
  std::string relative;
  std::string copy_from;  // empty: produced by the export
};

}  // namespace

Scene HabitatStage(const Scene& scene, const BakeOptions& bake) {
  Scene stage = scene.images.empty() ? BakeTextures(scene, bake) : scene;
  const StageFrame frame = ZUpFrame(kZUpSource);
  for (Vec3f& v : stage.vertices) v = frame.ToFile(v);
  for (Vec3f& n : stage.normals) n = frame.NormalToFile(n);
  if (!stage.vertices.empty()) stage.bounds.min = stage.bounds.max = stage.vertices[0];
  for (const Vec3f& v : stage.vertices) {
    for (int i = 0; i < 3; ++i) {
      stage.bounds.min[i] = std::min(stage.bounds.min[i], v[i]);
      stage.bounds.max[i] = std::max(stage.bounds.max[i], v[i]);
    }
  }
  // habitat reads no budvln semantics: no objects, rooms or object ids.
  stage.objects.clear();
  stage.rooms.clear();
  std::fill(stage.triangle_object.begin(), stage.triangle_object.end(), -1);
  return stage;
}

HabitatExportSummary ExportHabitat(const std::string& in_dir, const std::string& out_dir,
                                   const HabitatExportOptions& options) {
  HabitatExportSummary summary;
  summary.name = options.name;
  if (summary.name.empty())
    summary.name = fs::absolute(fs::path(in_dir)).lexically_normal().filename().string();
  if (summary.name.empty() || summary.name == "." || summary.name == ".." ||
      summary.name.find('/') != std::string::npos) {
    Fail("export-habitat: dataset name '{}' is not a folder name (give --name)", summary.name);
  }
  summary.splits = options.splits.empty() ? ListSplits(in_dir) : options.splits;
  if (summary.splits.empty()) Fail("{}: no splits (<split>/<split>.json.gz) found", in_dir);
  const std::string scenes_dir =
      options.scenes_dir.empty() ? (fs::path(in_dir) / "scenes").string() : options.scenes_dir;

  // Every scene of every split, each id checked; the targets, checked
  // before anything is written.
  std::set<std::string> scene_ids;
  std::map<std::string, std::set<std::string>> globs;  // <top> -> "*/*" patterns of its stems
  std::vector<Target> targets;
  const fs::path datasets = fs::path("datasets") / summary.name;
  for (const std::string& split : summary.splits) {
    const Dataset d = ReadDataset(in_dir, split);
    for (const Episode& e : d.episodes) {
      if (scene_ids.insert(e.scene_id).second) {
        const std::vector<std::string> parts = CheckedParts(
            e.scene_id, fmt::format("{}: episode {}", EpisodesPath(in_dir, split), e.episode_id));
        std::string glob;
        for (size_t i = 1; i + 1 < parts.size(); ++i) glob += "*/";
        globs[parts[0]].insert(glob + "*");
      }
    }
    summary.episodes += static_cast<int64_t>(d.episodes.size());
    const fs::path split_dir = datasets / split;
    targets.push_back({(split_dir / (split + ".json.gz")).string(), EpisodesPath(in_dir, split)});
    if (fs::exists(GroundTruthPath(in_dir, split))) {
      targets.push_back(
          {(split_dir / (split + "_gt.json.gz")).string(), GroundTruthPath(in_dir, split)});
    }
  }
  summary.scene_ids.assign(scene_ids.begin(), scene_ids.end());
  const fs::path scene_root = fs::path("scene_datasets");
  for (const auto& [top, unused] : globs) {
    targets.push_back({(scene_root / top / (top + ".scene_dataset_config.json")).string(), ""});
  }
  for (const std::string& id : summary.scene_ids) {
    const fs::path glb = scene_root / id;
    targets.push_back({glb.string(), ""});
    targets.push_back({fs::path(glb).replace_extension(".stage_config.json").string(), ""});
    targets.push_back({fs::path(glb).replace_extension(".navmesh").string(), ""});
  }
  if (!options.overwrite) {
    for (const Target& t : targets) {
      const fs::path path = fs::path(out_dir) / t.relative;
      if (fs::exists(path)) {
        Fail("{}: exists; export-habitat never overwrites (pass --overwrite)", path.string());
      }
    }
  }

  // The scenes, in parallel: each is loaded (our own files, in the world
  // frame), its navmesh taken as the dataset's (cache or build), baked,
  // turned Z-up and written.
  const std::vector<std::string>& ids = summary.scene_ids;
  auto export_scene = [&](size_t i) {
    BUDVLN_TSAN_ACQUIRE(&tsan_sync);
    const std::string in_path = (fs::path(scenes_dir) / ids[i]).string();
    const Scene scene = LoadScene(in_path, SceneFrame::kHabitat);
    const auto navmesh = NavMeshOf(scene, in_path, options.navmesh);
    const fs::path glb = fs::path(out_dir) / scene_root / ids[i];
    fs::create_directories(glb.parent_path());
    WriteFileAtomic(glb, EncodeGlb(HabitatStage(scene, options.bake), glb.string()));
    WriteFileAtomic(fs::path(glb).replace_extension(".stage_config.json"),
                    StageConfigJson(glb.filename().string()));
    navmesh->SaveHabitat(fs::path(glb).replace_extension(".navmesh").string());
    BUDVLN_TSAN_RELEASE(&tsan_sync);
  };
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  BUDVLN_TSAN_RELEASE(&tsan_sync);
  arena.execute([&] { tbb::parallel_for(size_t{0}, ids.size(), export_scene); });
  BUDVLN_TSAN_ACQUIRE(&tsan_sync);
  for (const auto& [top, patterns] : globs) {
    WriteFileAtomic(fs::path(out_dir) / scene_root / top / (top + ".scene_dataset_config.json"),
                    DatasetConfigJson(patterns));
  }
  // The episode files last.
  for (const Target& t : targets) {
    if (t.copy_from.empty()) continue;
    const fs::path path = fs::path(out_dir) / t.relative;
    fs::create_directories(path.parent_path());
    WriteFileAtomic(path, ReadFile(t.copy_from));
  }
  for (const Target& t : targets) summary.files.push_back(t.relative);
  std::sort(summary.files.begin(), summary.files.end());
  return summary;
}

}  // namespace budvln::env::gen
