// Dataset generation (budvln generate) on 1 and 2 threads: the tiny,
// quickstart and r2r presets, seed 1, written into a temporary directory that
// is removed afterwards. One iteration is one whole dataset; counters give
// houses and episodes per second of wall time. The r2r preset takes minutes
// per iteration: select it with --benchmark_filter=r2r.
//   build/release/bench/gen/budvln_bench_gen --benchmark_filter=Generate
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "gen/generate.h"

namespace budvln::env::gen {
namespace {

void GenerateBench(benchmark::State& state, PresetSizes sizes) {
  GenerateOptions o;
  o.sizes = sizes;
  o.seed = 1;
  o.gen.threads = static_cast<int>(state.range(0));
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("budvln_gen_bench_" + std::to_string(::getpid()));
  o.out_dir = dir.string();
  DatasetSummary s;
  for (auto _ : state) {
    s = GenerateDataset(o);
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    state.ResumeTiming();
  }
  int64_t episodes = 0;
  for (const auto& [split, n] : s.episodes) episodes += n;
  state.counters["houses/s"] =
      benchmark::Counter(static_cast<double>(s.houses) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["episodes/s"] =
      benchmark::Counter(static_cast<double>(episodes) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_GenerateTiny(benchmark::State& state) { GenerateBench(state, kTinySizes); }
void BM_GenerateQuickstart(benchmark::State& state) { GenerateBench(state, kQuickstartSizes); }
void BM_GenerateR2r(benchmark::State& state) { GenerateBench(state, kR2rSizes); }

BENCHMARK(BM_GenerateTiny)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GenerateQuickstart)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(BM_GenerateR2r)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace budvln::env::gen

BENCHMARK_MAIN();
