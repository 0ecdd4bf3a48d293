// Training throughput of the learner with N actor threads in one process
// (`budvln train`, DDS loopback) against the learner plus N actor processes
// (`budvln learner` + N x `budvln actor`, same DDS profile), N = 1, 2, 4, 8.
// The job: the `tiny` preset, 24 IL updates of 8 demonstrations at 64x64,
// each actor with 2 envs and 1 thread; no evaluation. The figure is env
// steps per wall second from the first to the last update (metrics.jsonl),
// so process start-up and dataset loading are excluded for both.
//
//   ./build/release/bench/apps/budvln_bench_apps --benchmark_repetitions=3
//       --benchmark_report_aggregates_only=true      (one command line)
//
// Its early runs hung at times: two transport bugs, both fixed
// (docs/history/benchmarks.md, "distributed").
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path& Root() {
  static const fs::path* root = [] {
    auto* p = new fs::path(fs::temp_directory_path() /
                           ("budvln_distributed_bench_" + std::to_string(::getpid())));
    fs::create_directories(*p);
    const std::string cmd = std::string(BUDVLN_BINARY) + " generate --preset tiny --quiet --out " +
                            (*p / "data").string() + " >/dev/null";
    if (std::system(cmd.c_str()) != 0) std::abort();
    std::atexit([] {
      fs::remove_all(fs::temp_directory_path() /
                     ("budvln_distributed_bench_" + std::to_string(::getpid())));
    });
    return p;
  }();
  return *root;
}

// Writes the job's config and returns its path.
fs::path Config(int actors, int domain) {
  const fs::path file = Root() / ("config_" + std::to_string(domain) + ".yaml");
  std::ofstream out(file);
  out << "run: {root: " << (Root() / "runs").string() << ", name: r, seed: 3, threads: 1, "
      << "log_level: warn}\n"
      << "data: {dir: " << (Root() / "data").string() << ", generate_preset: '', "
      << "eval_splits: []}\n"
      << "env: {scenes_dir: " << (Root() / "data" / "scenes").string() << "}\n"
      << "transport: {backend: dds, profile: loopback, domain_id: " << domain << "}\n"
      << "actors: {in_process: " << actors << ", envs: 2, threads: 1}\n"
      << "pretrain: {updates: 24, instructions_per_update: 8}\n";
  return file;
}

// Env steps per second between the first and the last update of the run.
double StepsPerSecond() {
  std::ifstream in(Root() / "runs" / "r" / "metrics.jsonl");
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  if (lines.size() < 2) return 0;
  const auto& a = lines.front();
  const auto& b = lines.back();
  const double steps = b["env_steps"].get<double>() - a["env_steps"].get<double>();
  const double seconds = b["wall_seconds"].get<double>() - a["wall_seconds"].get<double>();
  return seconds > 0 ? steps / seconds : 0;
}

void Run(benchmark::State& state, bool processes) {
  const int n = static_cast<int>(state.range(0));
  const std::string bin = BUDVLN_BINARY;
  double rate_sum = 0;
  int runs = 0;
  for (auto _ : state) {
    const int domain = 150 + static_cast<int>((::getpid() + runs * 7 + n) % 50);
    const fs::path config = Config(n, domain);
    std::string cmd;
    if (processes) {
      // `budvln learner` would fine-tune after pretraining: no BudVLN updates.
      cmd = "(" + bin + " learner --config " + config.string() +
            " --set learner.updates=0 --overwrite >/dev/null 2>&1 & ";
      for (int i = 0; i < n; ++i) {
        cmd += bin + " actor --config " + config.string() + " >/dev/null 2>&1 & ";
      }
      cmd += "wait)";
    } else {
      cmd = bin + " pretrain --config " + config.string() + " --overwrite >/dev/null 2>&1";
    }
    if (std::system(cmd.c_str()) != 0) {
      state.SkipWithError("the job failed");
      return;
    }
    const double rate = StepsPerSecond();
    state.SetIterationTime(rate > 0 ? 1.0 / rate : 0);  // seconds per env step
    rate_sum += rate;
    ++runs;
  }
  state.counters["steps_per_s"] = runs ? rate_sum / runs : 0;
}

void BM_ActorThreads(benchmark::State& state) { Run(state, false); }
void BM_ActorProcesses(benchmark::State& state) { Run(state, true); }

// N = 1, 2, 4, 8, one job per repetition, timed by the job itself.
void Sweep(benchmark::internal::Benchmark* b) {
  b->ArgName("N")->Arg(1)->Arg(2)->Arg(4)->Arg(8);
  b->UseManualTime()->Iterations(1)->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_ActorThreads)->Apply(Sweep);
BENCHMARK(BM_ActorProcesses)->Apply(Sweep);

}  // namespace

BENCHMARK_MAIN();
