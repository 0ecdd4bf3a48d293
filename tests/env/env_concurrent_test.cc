// Many Envs over one shared NavMesh: 1 thread and 4 threads stepping the same
// 64 episodes give bitwise-identical trajectories (run under TSan by
// scripts/test, label 'concurrent').
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "env/env.h"
#include "env/oracle.h"
#include "env/sample_scenes.h"

namespace budvln::env {
namespace {

constexpr uint64_t kSeed = 4242;
constexpr int kEpisodes = 64;
constexpr double kOracleProbability = 0.7;

struct Trajectory {
  std::vector<AgentPose> poses;
  std::vector<bool> collisions;
  EpisodeMetrics metrics;
};

std::vector<Episode> MakeEpisodes(const std::shared_ptr<const NavMesh>& mesh) {
  NavQuery q(mesh);
  Rng rng(kSeed);
  std::vector<Episode> out;
  for (int i = 0; i < kEpisodes; ++i) {
    Episode e;
    e.episode_id = i;
    e.start_position = ToDouble(q.RandomPoint(&rng, mesh->largest_island()).position);
    e.goal_position = ToDouble(q.RandomPoint(&rng, mesh->largest_island()).position);
    e.start_rotation = QuaternionFromYaw(rng.Uniform(-kPi, kPi));
    e.reference_path = {e.start_position, e.goal_position};
    out.push_back(e);
  }
  return out;
}

// A noisy oracle: each episode's randomness comes from its own stream.
Trajectory Run(Env* env, const Episode& e) {
  Rng rng = Rng::Stream(kSeed, "policy", static_cast<uint64_t>(e.episode_id));
  env->Reset(e);
  Trajectory t;
  t.poses.push_back(env->pose());
  while (!env->done()) {
    Action a = OracleAction(env);
    if (!rng.Bernoulli(kOracleProbability)) a = static_cast<Action>(1 + rng.UniformInt(3));
    t.collisions.push_back(env->Step(a).collided);
    t.poses.push_back(env->pose());
  }
  t.metrics = env->Metrics();
  return t;
}

std::vector<Trajectory> RunAll(const std::shared_ptr<const NavMesh>& mesh,
                               const std::vector<Episode>& episodes, int threads) {
  std::vector<Trajectory> out(episodes.size());
  std::atomic<size_t> next{0};
  auto worker = [&] {
    Env env(mesh, EnvConfig{});
    for (size_t i = next++; i < episodes.size(); i = next++) out[i] = Run(&env, episodes[i]);
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return out;
}

TEST(EnvConcurrent, OneAndFourThreadsGiveIdenticalTrajectories) {
  const auto mesh = NavMesh::Build(RoomGrid(2, 5, 4), NavMeshConfig{});
  const std::vector<Episode> episodes = MakeEpisodes(mesh);
  const auto one = RunAll(mesh, episodes, 1);
  const auto four = RunAll(mesh, episodes, 4);
  int steps = 0;
  for (size_t i = 0; i < episodes.size(); ++i) {
    ASSERT_EQ(one[i].poses.size(), four[i].poses.size()) << "episode " << i;
    for (size_t k = 0; k < one[i].poses.size(); ++k) {
      ASSERT_TRUE(one[i].poses[k] == four[i].poses[k]) << "episode " << i << " step " << k;
    }
    EXPECT_EQ(one[i].collisions, four[i].collisions);
    EXPECT_EQ(one[i].metrics.distance_to_goal, four[i].metrics.distance_to_goal);
    EXPECT_EQ(one[i].metrics.ndtw, four[i].metrics.ndtw);
    EXPECT_EQ(one[i].metrics.spl, four[i].metrics.spl);
    steps += static_cast<int>(one[i].collisions.size());
  }
  EXPECT_GT(steps, kEpisodes * 10);  // real episodes, not immediate stops
}

}  // namespace
}  // namespace budvln::env
