// `budvln generate --preset NAME --seed S --out DIR`: a procedural dataset
// (houses, R2R-style episodes, instructions) in the VLN-CE format; see
// gen/generate.h for what is written where.
#include <chrono>
#include <cstdio>
#include <string>

#include "apps/cli.h"
#include "core/rng.h"
#include "env/env_config.h"
#include "gen/gen_config.h"
#include "gen/generate.h"

namespace budvln::apps {
namespace {

constexpr int kBarWidth = 30;

struct GenerateArgs {
  ConfigArgs config;
  std::string preset = "quickstart";
  uint64_t seed = 1;
  std::string out;
  int threads = 0;  // 0: gen.threads from the config
  bool quiet = false;
};

void PrintBar(int done, int total, double seconds) {
  const int filled = total > 0 ? done * kBarWidth / total : kBarWidth;
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kBarWidth, ' ');
  std::fprintf(stderr, "\rgenerating [%s] %d/%d houses  %.1f s", bar.c_str(), done, total, seconds);
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

void Run(const GenerateArgs& a) {
  const config::Config cfg = LoadConfig(a.config);
  env::gen::GenerateOptions o;
  o.sizes = env::gen::ReadPreset(cfg, a.preset);
  o.seed = a.seed;
  o.gen = env::gen::GenConfigSection().Read(cfg);
  if (a.threads > 0) o.gen.threads = a.threads;
  o.env = env::EnvConfigSection().Read(cfg);
  o.navmesh = env::NavMeshConfigSection().Read(cfg);
  o.out_dir = a.out;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  env::gen::Progress progress;
  if (!a.quiet) progress = [&](int done, int total) { PrintBar(done, total, elapsed()); };
  const env::gen::DatasetSummary s = env::gen::GenerateDataset(o, progress);
  std::printf("%s: preset %s, seed %llu, %d houses (%d layouts drawn), %.1f s, %d threads\n",
              a.out.c_str(), a.preset.c_str(), static_cast<unsigned long long>(a.seed), s.houses,
              static_cast<int>(s.house_attempts), elapsed(), o.gen.threads);
  for (int sp = 0; sp < env::gen::kNumSplits; ++sp) {
    const auto split = static_cast<env::gen::Split>(sp);
    const int houses = split == env::gen::Split::kValSeen
                           ? s.split_houses.count(env::gen::Split::kTrain)
                                 ? s.split_houses.at(env::gen::Split::kTrain)
                                 : 0
                       : s.split_houses.count(split) ? s.split_houses.at(split)
                                                     : 0;
    std::printf("  %-10s %6lld episodes in %d houses\n", env::gen::SplitName(split).c_str(),
                static_cast<long long>(s.episodes.at(split)), houses);
  }
  std::printf("  vocabulary %lld words; scenes in %s/scenes (set env.scenes_dir to it)\n",
              static_cast<long long>(s.vocab_size), a.out.c_str());
}

}  // namespace

void RegisterGenerateCommand(CLI::App* app) {
  auto* cmd = app->add_subcommand(
      "generate", "Generate a procedural house dataset (VLN-CE format) into a directory");
  static GenerateArgs args;
  AddConfigOptions(cmd, &args.config);
  cmd->add_option("--preset", args.preset, "Dataset size: quickstart, r2r or tiny")
      ->capture_default_str();
  cmd->add_option("--seed", args.seed, "Seed; the same seed gives byte-identical output")
      ->capture_default_str();
  cmd->add_option("--out", args.out, "Output directory")->required();
  cmd->add_option("--threads", args.threads,
                  "Worker threads (default gen.threads); never changes the output");
  cmd->add_flag("--quiet", args.quiet, "No progress bar");
  cmd->callback([] { Run(args); });
}

}  // namespace budvln::apps
