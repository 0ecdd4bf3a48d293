#include "env/dataset_check.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include "core/error.h"
#include "env/env.h"
#include "env/ground_truth.h"
#include "env/vocab.h"

namespace budvln::env {
namespace {

double PathLength(const std::vector<Vec3d>& p) {
  double d = 0;
  for (size_t i = 1; i < p.size(); ++i) {
    d += std::sqrt((p[i][0] - p[i - 1][0]) * (p[i][0] - p[i - 1][0]) +
                   (p[i][1] - p[i - 1][1]) * (p[i][1] - p[i - 1][1]) +
                   (p[i][2] - p[i - 1][2]) * (p[i][2] - p[i - 1][2]));
  }
  return d;
}

}  // namespace

DatasetCheckReport CheckDataset(const Dataset& dataset, SceneCache* scenes, const EnvConfig& config,
                                double tolerance_m) {
  DatasetCheckReport r;
  r.split = dataset.split;
  r.vocab_size = static_cast<int64_t>(dataset.vocab.size());
  std::map<std::string, std::unique_ptr<Env>> envs;  // one per scene
  std::set<std::string> bad_scenes;
  std::set<int64_t> trajectories;
  int64_t with_gt = 0, measured = 0;
  for (const Episode& e : dataset.episodes) {
    ++r.episodes;
    trajectories.insert(e.trajectory_id);
    r.mean_instruction_words += static_cast<double>(Tokenize(e.instruction_text).size());
    r.mean_reference_length_m += PathLength(e.reference_path);
    r.mean_file_geodesic_m += e.geodesic_distance;
    auto fail = [&](const std::string& problem) {
      ++r.failed;
      r.problems.push_back("episode " + std::to_string(e.episode_id) + ": " + problem);
    };
    auto it = envs.find(e.scene_id);
    if (it == envs.end()) {
      try {
        auto loaded = scenes->Get(e.scene_id);
        it = envs.emplace(e.scene_id, std::make_unique<Env>(loaded->navmesh, config)).first;
      } catch (const Error& err) {
        bad_scenes.insert(e.scene_id);
        fail(err.what());
        continue;
      }
    }
    Env* env = it->second.get();
    try {
      env->Reset(e);
    } catch (const Error& err) {
      fail(err.what());
      continue;
    }
    ++measured;
    r.mean_geodesic_m += env->l_star();
    r.max_geodesic_mismatch_m =
        std::max(r.max_geodesic_mismatch_m, std::abs(env->l_star() - e.geodesic_distance));
    if (!e.gt_actions.empty()) {
      ++with_gt;
      r.mean_gt_steps += static_cast<double>(e.gt_actions.size());
      const ReplayReport replay = ReplayGroundTruth(env, e, tolerance_m);
      if (!replay.ok) fail("ground truth: " + replay.problem);
    } else if (dataset.has_gt) {
      fail("no ground truth in the _gt file");
    }
  }
  r.scenes = static_cast<int64_t>(envs.size() + bad_scenes.size());
  r.trajectories = static_cast<int64_t>(trajectories.size());
  const double n = std::max<double>(1, static_cast<double>(r.episodes));
  r.mean_instruction_words /= n;
  r.mean_reference_length_m /= n;
  r.mean_file_geodesic_m /= n;
  r.mean_geodesic_m /= std::max<double>(1, static_cast<double>(measured));
  r.mean_gt_steps /= std::max<double>(1, static_cast<double>(with_gt));
  return r;
}

}  // namespace budvln::env
