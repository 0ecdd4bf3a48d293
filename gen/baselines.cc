#include "gen/baselines.h"

#include <spdlog/fmt/fmt.h>

#include <cmath>

#include "core/rng.h"
#include "env/env.h"
#include "env/oracle.h"

namespace budvln::env::gen {
namespace {

enum Agent { kOracle = 0, kRandom = 1, kForward = 2, kNumAgents = 3 };
const char* const kAgentNames[kNumAgents] = {"oracle", "random", "forward"};

Action Draw(const BaselinePriors& p, Rng* rng) {
  const double u = rng->Uniform();
  double acc = 0;
  for (int a = 0; a < kNumActions; ++a) {
    acc += p.action_freq[a];
    if (u < acc) return static_cast<Action>(a);
  }
  return Action::kForward;
}

EpisodeMetrics Run(Agent agent, const Episode& e, const BaselinePriors& priors, Env* env,
                   uint64_t seed) {
  env->Reset(e);
  if (agent == kOracle) {
    WaypointOracle oracle(env, e.reference_path);
    while (!env->done()) env->Step(oracle.Next(env));
  } else if (agent == kRandom) {
    Rng rng = Rng::Stream(seed, "random_agent", static_cast<uint64_t>(e.episode_id));
    while (!env->done()) env->Step(Draw(priors, &rng));
  } else {
    for (int i = 0; i < priors.forward_steps && !env->done(); ++i) env->Step(Action::kForward);
    if (!env->done()) env->Step(Action::kStop);
  }
  return env->Metrics();
}

}  // namespace

BaselinePriors ComputePriors(const std::vector<Episode>& train) {
  BaselinePriors p;
  double total = 0, forward = 0;
  for (const Episode& e : train) {
    for (uint8_t a : e.gt_actions) {
      if (a < kNumActions) p.action_freq[a] += 1, total += 1;
    }
    forward += e.gt_forward_steps;
  }
  if (total > 0) {
    for (double& f : p.action_freq) f /= total;
  }
  if (!train.empty()) p.forward_steps = static_cast<int32_t>(std::lround(forward / train.size()));
  return p;
}

std::vector<BaselineResult> RunBaselines(const std::vector<Episode>& episodes,
                                         const BaselinePriors& priors, SceneCache* scenes,
                                         const EnvConfig& env_config, uint64_t seed) {
  MetricsTable tables[kNumAgents];
  for (const Episode& e : episodes) {
    const auto scene = scenes->Get(e.scene_id);
    Env env(scene->navmesh, env_config);
    for (int a = 0; a < kNumAgents; ++a) {
      tables[a].Add(e.episode_id, Run(static_cast<Agent>(a), e, priors, &env, seed));
    }
  }
  std::vector<BaselineResult> out;
  out.reserve(kNumAgents);
  for (int a = 0; a < kNumAgents; ++a) out.push_back({kAgentNames[a], tables[a].Mean()});
  return out;
}

std::string FormatBaselines(const std::string& split, const std::vector<BaselineResult>& results) {
  std::string out = fmt::format("{:<12}{:<9}{:>7}{:>7}{:>7}{:>7}{:>7}{:>7}{:>8}\n", split, "agent",
                                "SR", "SPL", "nDTW", "NE", "TL", "OS", "steps");
  for (const BaselineResult& r : results) {
    const MeanMetrics& m = r.mean;
    out += fmt::format("{:<12}{:<9}{:>7.3f}{:>7.3f}{:>7.3f}{:>7.2f}{:>7.2f}{:>7.3f}{:>8.1f}\n", "",
                       r.agent, m.success, m.spl, m.ndtw, m.distance_to_goal, m.path_length,
                       m.oracle_success, m.steps_taken);
  }
  return out;
}

}  // namespace budvln::env::gen
