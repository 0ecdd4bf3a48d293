// Actor throughput: env steps per second of one ActorCore holding M env
// copies on T threads, 64x64 RGB, the default policy (model/ defaults, the
// visual encoder included), every step a sampled policy action (Eval
// protocol at temperature 1, so no step is skipped by the oracle). Each
// benchmark iteration is one Tick: M renders, one batched policy call per
// inference block, M env steps; finished slots are refilled at once so all M
// stay busy. Scenes: the `tiny` preset, generated once into a temporary
// directory (seed 1).
//
//   ./build/release/bench/actors/budvln_bench_actors --benchmark_repetitions=3
//       --benchmark_report_aggregates_only=true      (one command line)
//
// Counters: steps_per_s (env steps per wall second), and the share of the
// Tick spent rendering, stepping envs and in inference (ActorCounters).
// BM_ActorTickEncoder: the same with a pretrained ResNet-18 (see below).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "actors/actor_core.h"
#include "core/log.h"
#include "env/dataset.h"
#include "env/render/render_config.h"
#include "env/scene_cache.h"
#include "gen/generate.h"
#include "model/model_config.h"
#include "model/onnx_encoder.h"

namespace budvln::actors {
namespace {

namespace fs = std::filesystem;

struct Data {
  fs::path dir;
  env::Dataset train;
  std::unique_ptr<env::SceneCache> scenes;
};

const Data& TinyData() {
  static Data* data = [] {
    auto* d = new Data;
    d->dir = fs::temp_directory_path() / ("budvln_actor_bench_" + std::to_string(::getpid()));
    env::gen::GenerateOptions o;
    o.sizes = env::gen::kTinySizes;
    o.out_dir = d->dir.string();
    env::gen::GenerateDataset(o);
    d->train = env::ReadDataset(d->dir.string(), "train");
    d->scenes =
        std::make_unique<env::SceneCache>((d->dir / "scenes").string(), env::NavMeshConfig{});
    std::atexit([] {
      fs::remove_all(fs::temp_directory_path() /
                     ("budvln_actor_bench_" + std::to_string(::getpid())));
    });
    return d;
  }();
  return *data;
}

// Ticks an ActorCore of `envs` copies on `threads` threads (see the top).
void RunActor(benchmark::State& state, const model::ModelConfig& model_config,
              const env::RenderConfig& render_config, int envs, int threads) {
  const Data& data = TinyData();
  ActorConfig config;
  config.envs = envs;
  config.threads = threads;
  model::Threads pool(threads);
  EpisodeLookup lookup = [&](const std::string&, int64_t id) -> const Episode& {
    return *data.train.Find(id);
  };
  ActorCore core(config, model_config, env::EnvConfig{}, render_config, TriggerConfig{}, lookup,
                 data.scenes.get(), &pool);
  uint64_t next = 1;
  auto offer = [&] {
    while (core.free_slots() > 0) {
      Task t;
      t.task_id = next;
      t.split = "train";
      t.episode_id = data.train.episodes[next % data.train.episodes.size()].episode_id;
      t.protocol = Protocol::kEval;
      t.seed = next;
      t.temperature = 1.f;
      ++next;
      core.Offer(t);
    }
  };
  std::vector<Rollout> out;
  offer();
  for (int i = 0; i < 3; ++i) core.Tick(&out);  // scenes loaded, buffers sized
  const ActorCounters before = core.counters();
  for (auto _ : state) {
    offer();
    core.Tick(&out);
    out.clear();
  }
  const ActorCounters& after = core.counters();
  const double steps = double(after.runners.env_steps - before.runners.env_steps);
  const double render = after.seconds_render - before.seconds_render;
  const double env = after.seconds_env - before.seconds_env;
  const double inference = after.seconds_inference - before.seconds_inference;
  const double total = render + env + inference;
  state.SetItemsProcessed(static_cast<int64_t>(steps));
  state.counters["steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.counters["render_share"] = total > 0 ? render / total : 0;
  state.counters["env_share"] = total > 0 ? env / total : 0;
  state.counters["inference_share"] = total > 0 ? inference / total : 0;
}

void BM_ActorTick(benchmark::State& state) {
  InitLogging("warn");
  RunActor(state, model::ModelConfig{}, env::RenderConfig{}, static_cast<int>(state.range(0)),
           static_cast<int>(state.range(1)));
}
BENCHMARK(BM_ActorTick)
    ->ArgNames({"envs", "threads"})
    ->ArgsProduct({{1, 4, 16}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// The same at size x size frames, 8 envs on 2 threads, seeing through a
// pretrained ResNet-18 (model.rgb_encoder.onnx: BUDVLN_BENCH_ENCODERS's
// resnet18_<size>.onnx, made by bench/peers/run_encoder_peer.sh or
// scripts/export_encoder.py), or (encoder 0) through the default CNN at that
// size, its peer in the same run.
void BM_ActorTickEncoder(benchmark::State& state) {
  InitLogging("warn");
  const int size = static_cast<int>(state.range(0));
  const bool resnet = state.range(1) != 0;
  model::ModelConfig model_config;
  model_config.image_height = model_config.image_width = size;
  env::RenderConfig render_config;
  render_config.height = render_config.width = size;
  if (resnet) {
    const char* dir = std::getenv("BUDVLN_BENCH_ENCODERS");
    const std::string file =
        std::string(dir ? dir : "") + "/resnet18_" + std::to_string(size) + ".onnx";
    if (dir == nullptr || !fs::exists(file)) {
      state.SkipWithError("set BUDVLN_BENCH_ENCODERS (bench/peers/run_encoder_peer.sh makes it)");
      return;
    }
    model_config.rgb_encoder_onnx = file;
    model::ResolveEncoders(&model_config);
  }
  RunActor(state, model_config, render_config, 8, 2);
}
BENCHMARK(BM_ActorTickEncoder)
    ->ArgNames({"size", "resnet18"})
    ->ArgsProduct({{112, 224}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

}  // namespace
}  // namespace budvln::actors
BENCHMARK_MAIN();
