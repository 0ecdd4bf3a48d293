// `budvln dataset stats DIR` (path, step, instruction-length and vocabulary
// histograms against R2R-CE, printed and as DIR/stats.png) and `budvln
// dataset baselines DIR` (oracle, random and walk-forward agents on a split:
// SR, SPL, nDTW). They join the `dataset` command when another file has
// registered it first, else they create it.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/cli.h"
#include "env/dataset.h"
#include "env/env_config.h"
#include "env/scene_cache.h"
#include "gen/baselines.h"
#include "gen/dataset_stats.h"

namespace budvln::apps {
namespace {

struct StatsArgs {
  std::string dir;
  std::string png;  // default <dir>/stats.png
};

struct BaselineArgs {
  ConfigArgs config;
  std::string dir;
  std::string split = "val_unseen";
  std::string scenes;  // default <dir>/scenes
  uint64_t seed = 1;
};

CLI::App* DatasetCommand(CLI::App* app) {
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) {
    if (sub->get_name() == "dataset") return sub;
  }
  auto* cmd = app->add_subcommand("dataset", "Inspect datasets");
  cmd->require_subcommand(1);
  return cmd;
}

void RunStats(const StatsArgs& a) {
  std::vector<env::gen::SplitStats> stats;
  for (const std::string& split : env::ListSplits(a.dir)) {
    const env::Dataset d = env::ReadDataset(a.dir, split);
    stats.push_back(env::gen::ComputeSplitStats(split, d.episodes));
  }
  if (stats.empty()) Fail("{}: no splits found (expected <split>/<split>.json.gz)", a.dir);
  std::fputs(env::gen::FormatStats(stats).c_str(), stdout);
  const std::string png =
      a.png.empty() ? (std::filesystem::path(a.dir) / "stats.png").string() : a.png;
  env::gen::WriteStatsPng(stats, png);
  std::printf("histograms written to %s\n", png.c_str());
}

void RunBaselines(const BaselineArgs& a) {
  const config::Config cfg = LoadConfig(a.config);
  const env::EnvConfig env_config = env::EnvConfigSection().Read(cfg);
  const env::NavMeshConfig nav = env::NavMeshConfigSection().Read(cfg);
  const env::Dataset train = env::ReadDataset(a.dir, "train");
  const env::Dataset eval = env::ReadDataset(a.dir, a.split);
  const std::string scenes =
      a.scenes.empty() ? (std::filesystem::path(a.dir) / "scenes").string() : a.scenes;
  env::SceneCache cache(scenes, nav, env::SceneFrameOf(env_config.scene_frame));
  const env::gen::BaselinePriors priors = env::gen::ComputePriors(train.episodes);
  const auto results = env::gen::RunBaselines(eval.episodes, priors, &cache, env_config, a.seed);
  std::printf("%s: %zu episodes; random agent: train action frequencies; forward agent: %d steps\n",
              a.dir.c_str(), eval.episodes.size(), priors.forward_steps);
  std::fputs(env::gen::FormatBaselines(a.split, results).c_str(), stdout);
}

}  // namespace

void RegisterDatasetStatsCommands(CLI::App* app) {
  CLI::App* dataset = DatasetCommand(app);
  static StatsArgs stats;
  auto* s = dataset->add_subcommand(
      "stats", "Path, step, instruction-length and vocabulary histograms vs R2R-CE (+ PNG)");
  s->add_option("dir", stats.dir, "Dataset directory (holding <split>/<split>.json.gz)")
      ->required();
  s->add_option("--png", stats.png, "Where to write the histograms (default DIR/stats.png)");
  s->callback([] { RunStats(stats); });

  static BaselineArgs base;
  auto* b = dataset->add_subcommand(
      "baselines", "Oracle, random and walk-forward agents on a split (SR, SPL, nDTW)");
  AddConfigOptions(b, &base.config);
  b->add_option("dir", base.dir, "Dataset directory")->required();
  b->add_option("--split", base.split, "Split to evaluate")->capture_default_str();
  b->add_option("--scenes", base.scenes, "Scenes directory (default DIR/scenes)");
  b->add_option("--seed", base.seed, "Seed of the random agent")->capture_default_str();
  b->callback([] { RunBaselines(base); });
}

}  // namespace budvln::apps
