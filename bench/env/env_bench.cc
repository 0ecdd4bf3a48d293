// Env throughput without rendering on the 10-room scene (RoomGrid(2, 5, 4)),
// single thread: geodesic queries per second and env steps per second with
// distance-to-goal computed after every step. Deterministic: fixed seeds.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "env/env.h"
#include "env/oracle.h"
#include "env/sample_scenes.h"

namespace budvln::env {
namespace {

constexpr uint64_t kSeed = 20261213;
constexpr int kEpisodes = 64;
constexpr int kPairs = 1024;

const std::shared_ptr<const NavMesh>& TenRoomMesh() {
  static const auto* mesh =
      new std::shared_ptr<const NavMesh>(NavMesh::Build(RoomGrid(2, 5, 4), NavMeshConfig{}));
  return *mesh;
}

// Random start/goal pairs on the main island.
std::vector<Episode> MakeEpisodes(NavQuery* q, int n) {
  Rng rng(kSeed);
  const int32_t island = q->mesh().largest_island();
  std::vector<Episode> out;
  for (int i = 0; i < n; ++i) {
    Episode e;
    e.episode_id = i;
    e.start_position = ToDouble(q->RandomPoint(&rng, island).position);
    e.goal_position = ToDouble(q->RandomPoint(&rng, island).position);
    e.start_rotation = QuaternionFromYaw(rng.Uniform(-kPi, kPi));
    e.reference_path = {e.start_position, e.goal_position};
    out.push_back(e);
  }
  return out;
}

void BM_GeodesicDistance(benchmark::State& state) {
  NavQuery q(TenRoomMesh());
  Rng rng(kSeed);
  const int32_t island = q.mesh().largest_island();
  std::vector<std::pair<NavPoint, NavPoint>> pairs;
  for (int i = 0; i < kPairs; ++i) {
    pairs.push_back({q.RandomPoint(&rng, island), q.RandomPoint(&rng, island)});
  }
  size_t i = 0;
  double sum = 0;
  for (auto _ : state) {
    const auto& [a, b] = pairs[i++ % pairs.size()];
    sum += q.GeodesicDistance(a, b);
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
  state.counters["polygons"] = q.mesh().num_polygons();
}
BENCHMARK(BM_GeodesicDistance);

// A policy-like action stream: forward half the time, turns otherwise, STOP
// never; every 100 steps the env is reset to the next episode (the reset is
// timed too).
void BM_EnvStep(benchmark::State& state) {
  EnvConfig config;
  Env env(TenRoomMesh(), config);
  const std::vector<Episode> episodes = MakeEpisodes(env.query(), kEpisodes);
  Rng rng(kSeed + 1);
  std::vector<Action> actions(4096);
  for (Action& a : actions) {
    const uint64_t r = rng.UniformInt(4);
    a = r < 2 ? Action::kForward : (r == 2 ? Action::kTurnLeft : Action::kTurnRight);
  }
  constexpr int kEpisodeSteps = 100;
  size_t e = 0, k = 0;
  int steps = 0;
  env.Reset(episodes[0]);
  double sum = 0;
  for (auto _ : state) {
    if (steps == kEpisodeSteps || env.done()) {
      env.Reset(episodes[++e % episodes.size()]);  // counted: one reset per 100 steps
      steps = 0;
    }
    sum += env.Step(actions[k++ % actions.size()]).distance_to_goal;
    ++steps;
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
// Threads(2): two envs over the one shared navmesh (the machine has 2 cores).
BENCHMARK(BM_EnvStep)->Threads(1)->Threads(2)->UseRealTime();

// Oracle-driven episodes (Reset included): the cost of producing labelled
// demonstrations.
void BM_OracleEpisodeStep(benchmark::State& state) {
  Env env(TenRoomMesh(), EnvConfig{});
  const std::vector<Episode> episodes = MakeEpisodes(env.query(), kEpisodes);
  size_t e = 0;
  env.Reset(episodes[0]);
  for (auto _ : state) {
    if (env.done()) env.Reset(episodes[++e % episodes.size()]);
    env.Step(OracleAction(&env));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OracleEpisodeStep);

}  // namespace
}  // namespace budvln::env

BENCHMARK_MAIN();
