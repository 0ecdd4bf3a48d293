// VecEnv (python/vec_env.h) from C++: env steps per second of N env copies
// on T threads, 64x64 RGB + depth, uniformly random actions (no inference),
// the `tiny` preset's train split generated once into a temporary directory.
// bench/python_env.py measures the same through `import budvln` and
// compares the two (the Python path's target: >= 90% of this).
//
//   ./build/release/bench/python/budvln_bench_python --benchmark_repetitions=3
//       --benchmark_report_aggregates_only=true      (one command line)
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <vector>

#include "apps/cli.h"
#include "core/rng.h"
#include "gen/generate.h"
#include "python/vec_env.h"

namespace budvln::python {
namespace {

namespace fs = std::filesystem;

const std::string& TinyDir() {
  static const std::string* dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("budvln_vec_env_bench_" + std::to_string(::getpid()));
    env::gen::GenerateOptions o;
    o.sizes = env::gen::kTinySizes;
    o.out_dir = d.string();
    env::gen::GenerateDataset(o);
    std::atexit([] {
      fs::remove_all(fs::temp_directory_path() /
                     ("budvln_vec_env_bench_" + std::to_string(::getpid())));
    });
    return new std::string(d.string());
  }();
  return *dir;
}

void BM_VecEnvStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const config::Config cfg = config::Config::Load(apps::FullSchema(), "", {});
  VecEnv env(cfg, TinyDir(), "train", n, threads, 1);
  env.Reset();
  Rng rng(1);
  std::vector<int32_t> actions(static_cast<size_t>(n));
  for (auto _ : state) {
    for (int32_t& a : actions) a = static_cast<int32_t>(rng.UniformInt(kNumActions));
    env.Step(actions);
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VecEnvStep)->Args({8, 1})->Args({8, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace budvln::python

BENCHMARK_MAIN();
