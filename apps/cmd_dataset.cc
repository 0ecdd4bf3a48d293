// `budvln dataset check DIR` validates a VLN-CE dataset against our env and
// prints statistics; `budvln dataset map` draws a top-down PNG of a scene
// with the navmesh, rooms, objects and an episode's reference and agent path;
// `budvln dataset export-habitat IN OUT` writes a generated dataset in
// habitat-sim's layout (gen/habitat_export.h).
#include <fmt/ranges.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "apps/cli.h"
#include "core/error.h"
#include "env/dataset.h"
#include "env/dataset_check.h"
#include "env/env_config.h"
#include "env/map.h"
#include "env/scene_cache.h"
#include "env/scene_io.h"
#include "gen/habitat_export.h"

namespace budvln::apps {
namespace {

// Problems printed per split before "... and N more".
constexpr size_t kMaxProblemsShown = 20;

struct CheckArgs {
  ConfigArgs config;
  std::string dir;
  std::vector<std::string> splits;
  std::string scenes;
  double tolerance = env::kDefaultReplayTolerance;
};

struct MapArgs {
  ConfigArgs config;
  std::string scene;  // a .glb; or found from the episode's scene_id
  std::string dataset;
  std::string split;
  int64_t episode = -1;
  std::string predictions;
  std::string out;
  double scale = env::MapOptions{}.pixels_per_metre;
};

struct ExportArgs {
  ConfigArgs config;
  std::string in, out, scenes;
  env::gen::HabitatExportOptions options;
};

// --scenes, else <dir>/scenes when it exists (where `budvln generate` puts
// them), else env.scenes_dir.
std::string ScenesDir(const std::string& flag, const std::string& dir,
                      const env::EnvConfig& config) {
  return flag.empty() ? env::ScenesDirOf(dir, config.scenes_dir) : flag;
}

void RunCheck(const CheckArgs& a) {
  const config::Config cfg = LoadConfig(a.config);
  const env::EnvConfig env_config = env::EnvConfigSection().Read(cfg);
  env::SceneCache scenes(ScenesDir(a.scenes, a.dir, env_config),
                         env::NavMeshConfigSection().Read(cfg),
                         env::SceneFrameOf(env_config.scene_frame));
  std::vector<std::string> splits = a.splits.empty() ? env::ListSplits(a.dir) : a.splits;
  if (splits.empty()) Fail("{}: no splits (<split>/<split>.json.gz) found", a.dir);
  int64_t failed = 0, total = 0;
  for (const std::string& split : splits) {
    const env::Dataset d = env::ReadDataset(a.dir, split);
    const env::DatasetCheckReport r = env::CheckDataset(d, &scenes, env_config, a.tolerance);
    std::printf("%s: %lld episodes, %lld trajectories, %lld scenes, vocabulary %lld words%s\n",
                split.c_str(), static_cast<long long>(r.episodes),
                static_cast<long long>(r.trajectories), static_cast<long long>(r.scenes),
                static_cast<long long>(r.vocab_size), d.has_gt ? ", with ground truth" : "");
    std::printf("  geodesic %.2f m (file %.2f m, max difference %.3f m), reference path %.2f m\n",
                r.mean_geodesic_m, r.mean_file_geodesic_m, r.max_geodesic_mismatch_m,
                r.mean_reference_length_m);
    std::printf("  instructions %.1f words, gt %.1f actions\n", r.mean_instruction_words,
                r.mean_gt_steps);
    for (size_t i = 0; i < r.problems.size() && i < kMaxProblemsShown; ++i) {
      std::printf("  problem: %s\n", r.problems[i].c_str());
    }
    if (r.problems.size() > kMaxProblemsShown) {
      std::printf("  ... and %zu more problems\n", r.problems.size() - kMaxProblemsShown);
    }
    std::printf("  %s: %lld of %lld episodes ok\n", r.failed ? "FAILED" : "ok",
                static_cast<long long>(r.episodes - r.failed), static_cast<long long>(r.episodes));
    failed += r.failed;
    total += r.episodes;
  }
  if (failed > 0) Fail("{}: {} of {} episodes failed the check", a.dir, failed, total);
}

void RunMap(const MapArgs& a) {
  const config::Config cfg = LoadConfig(a.config);
  const env::EnvConfig env_config = env::EnvConfigSection().Read(cfg);
  std::optional<env::Dataset> dataset;
  const Episode* episode = nullptr;
  if (!a.dataset.empty()) {
    if (a.split.empty() || a.episode < 0)
      Fail("dataset map: --dataset needs --split and --episode");
    dataset = env::ReadDataset(a.dataset, a.split);
    episode = dataset->Find(a.episode);
    if (episode == nullptr) {
      Fail("{}: no episode {}", env::EpisodesPath(a.dataset, a.split), a.episode);
    }
  }
  std::string scene_path = a.scene;
  if (scene_path.empty()) {
    if (episode == nullptr) Fail("dataset map: give --scene or --dataset/--split/--episode");
    scene_path =
        (std::filesystem::path(ScenesDir("", a.dataset, env_config)) / episode->scene_id).string();
  }
  const env::Scene scene = env::LoadScene(scene_path, env::SceneFrameOf(env_config.scene_frame));
  const auto navmesh = env::NavMeshOf(scene, scene_path, env::NavMeshConfigSection().Read(cfg));
  env::MapLayers layers;
  layers.scene = &scene;
  layers.navmesh = navmesh.get();
  if (episode != nullptr) {
    layers.start = episode->start_position;
    layers.goal = episode->goal_position;
    layers.reference_path = episode->reference_path;
    layers.agent_path = episode->gt_locations;
  }
  if (!a.predictions.empty()) {
    if (episode == nullptr) Fail("dataset map: --predictions needs --episode");
    const env::Predictions p = env::ReadPredictions(a.predictions);
    const auto it = p.find(episode->episode_id);
    if (it == p.end()) Fail("{}: no episode {}", a.predictions, episode->episode_id);
    layers.agent_path.clear();
    for (const env::PredictionStep& s : it->second) layers.agent_path.push_back(s.position);
  }
  env::MapOptions options;
  options.pixels_per_metre = a.scale;
  options.success_radius_m = env_config.success_distance_m;
  const auto size = env::DrawTopDownMap(layers, options, a.out);
  std::printf("%s: %dx%d map of %s\n", a.out.c_str(), size[0], size[1], scene.id.c_str());
}

void RunExport(ExportArgs a) {
  const config::Config cfg = LoadConfig(a.config);
  const env::EnvConfig env_config = env::EnvConfigSection().Read(cfg);
  a.options.navmesh = env::NavMeshConfigSection().Read(cfg);
  a.options.scenes_dir = ScenesDir(a.scenes, a.in, env_config);
  const env::gen::HabitatExportSummary s = env::gen::ExportHabitat(a.in, a.out, a.options);
  std::printf("%s: exported %lld episodes in %zu scenes (splits: %s) for habitat-sim\n",
              a.out.c_str(), static_cast<long long>(s.episodes), s.scene_ids.size(),
              fmt::format("{}", fmt::join(s.splits, ", ")).c_str());
  std::printf("  episodes: %s/datasets/%s/<split>/<split>.json.gz\n", a.out.c_str(),
              s.name.c_str());
  std::printf("  scenes:   %s/scene_datasets/<scene_id> (+ .navmesh, .stage_config.json)\n",
              a.out.c_str());
}

}  // namespace

void RegisterDatasetCommand(CLI::App* app) {
  auto* cmd = app->add_subcommand("dataset", "Check VLN-CE datasets and draw scene maps");
  cmd->require_subcommand(1);

  static CheckArgs check;
  auto* c = cmd->add_subcommand(
      "check", "Validate a dataset (starts and goals on one island, gt replays) and print stats");
  AddConfigOptions(c, &check.config);
  c->add_option("dir", check.dir, "Dataset root holding <split>/<split>.json.gz")->required();
  c->add_option("--split", check.splits, "Split to check (repeatable; default: all)");
  c->add_option("--scenes", check.scenes,
                "Scenes directory (default: DIR/scenes if present, else env.scenes_dir)");
  c->add_option("--tolerance", check.tolerance, "Allowed gt location deviation (m)")
      ->capture_default_str();
  c->callback([] { RunCheck(check); });

  static MapArgs map;
  auto* m = cmd->add_subcommand("map", "Draw a top-down PNG of a scene and an episode");
  AddConfigOptions(m, &map.config);
  m->add_option("--scene", map.scene, "Scene .glb (default: the episode's scene)");
  m->add_option("--dataset", map.dataset, "Dataset root, to draw an episode");
  m->add_option("--split", map.split, "Split of the episode");
  m->add_option("--episode", map.episode, "Episode id");
  m->add_option("--predictions", map.predictions,
                "Leaderboard prediction file: draw its path instead of the gt path");
  m->add_option("--scale", map.scale, "Pixels per metre")->capture_default_str();
  m->add_option("-o,--out", map.out, "Output PNG")->required();
  m->callback([] { RunMap(map); });

  static ExportArgs ex;
  auto* x = cmd->add_subcommand(
      "export-habitat",
      "Write a generated dataset for habitat-sim and VLN-CE: Z-up textured .glb, habitat "
      ".navmesh, scene dataset config, datasets/<name>/<split>/<split>.json.gz");
  AddConfigOptions(x, &ex.config);
  x->add_option("in", ex.in, "Dataset root holding <split>/<split>.json.gz")->required();
  x->add_option("out", ex.out, "habitat data folder to write (scene_datasets/, datasets/)")
      ->required();
  x->add_option("--name", ex.options.name, "Folder under datasets/ (default: IN's name)");
  x->add_option("--split", ex.options.splits, "Split to export (repeatable; default: all)");
  x->add_option("--scenes", ex.scenes,
                "Scenes directory (default: IN/scenes if present, else env.scenes_dir)");
  x->add_option("--texels-per-m", ex.options.bake.texels_per_m,
                "Resolution of the baked pattern textures")
      ->capture_default_str();
  x->add_option("--period", ex.options.bake.period_m,
                "Metres of pattern one baked texture covers before it repeats")
      ->capture_default_str();
  x->add_option("--threads", ex.options.threads, "Worker threads (0: every core)")
      ->capture_default_str();
  x->add_flag("--overwrite", ex.options.overwrite, "Replace files that exist in OUT");
  x->callback([] { RunExport(ex); });
}

}  // namespace budvln::apps
