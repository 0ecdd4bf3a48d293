#include "python/tools.h"

#include <limits>

#include "core/error.h"
#include "env/env.h"
#include "env/nav_query.h"
#include "env/render/renderer.h"

namespace budvln::python {

std::map<int64_t, EpisodeMetrics> PredictionMetrics(const env::Dataset& dataset,
                                                    const env::Predictions& predictions,
                                                    const env::EnvConfig& config,
                                                    env::SceneCache* scenes) {
  env::MetricRules rules;
  rules.success_distance_m = config.success_distance_m;
  rules.ndtw_threshold_m = config.ndtw_threshold_m;
  std::map<int64_t, EpisodeMetrics> out;
  for (const auto& [id, path] : predictions) {
    const Episode* e = dataset.Find(id);
    if (e == nullptr) Fail("predictions: episode {} is not in split '{}'", id, dataset.split);
    if (path.empty()) Fail("predictions: episode {} has an empty path", id);
    const auto scene = scenes->Get(e->scene_id);
    env::NavQuery query(scene->navmesh);
    const env::NavPoint goal = query.Snap(env::ToFloat(e->goal_position));
    auto distance = [&](const Vec3d& p) {
      const env::NavPoint at = query.Snap(env::ToFloat(p));
      return at.valid() && goal.valid() ? query.GeodesicDistance(at, goal)
                                        : std::numeric_limits<double>::infinity();
    };
    env::EpisodeTracker tracker;
    tracker.Reset(path[0].position, distance(path[0].position), rules);
    for (size_t i = 1; i < path.size(); ++i) {
      tracker.Record(path[i].position, distance(path[i].position), path[i].stop, rules);
    }
    if (path.size() == 1 && path[0].stop) {
      tracker.Record(path[0].position, distance(path[0].position), true, rules);
    }
    const std::vector<Vec3d>& gt = e->gt_locations.empty() ? e->reference_path : e->gt_locations;
    out[id] = tracker.Compute(gt, rules);
  }
  return out;
}

View RenderPose(env::SceneCache* scenes, const std::string& scene_id, const Pose& pose,
                const env::RenderConfig& config) {
  const auto loaded = scenes->Get(scene_id);
  std::shared_ptr<const env::Scene> as_scene(loaded, &loaded->scene);
  const auto renderer = env::MakeRenderer(config, env::SharedRenderScene(as_scene));
  View v;
  v.rgb.resize(renderer->rgb_size());
  v.depth.resize(renderer->depth_size());
  renderer->Render(pose, v.rgb, v.depth);
  return v;
}

}  // namespace budvln::python
