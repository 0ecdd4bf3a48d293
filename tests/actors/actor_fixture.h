// A hand-built world for actor tests: the 2 x 3 RoomGrid scene, episodes
// between room centres with reference paths sampled along the geodesic path
// (waypoints ~2 m apart) and oracle ground truth, and a tiny policy.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "actors/actor_core.h"
#include "env/ground_truth.h"
#include "env/nav_query.h"
#include "env/render/render_config.h"
#include "env/sample_scenes.h"
#include "env/scene_cache.h"
#include "model/model_config.h"

namespace budvln::actors::testing {

inline constexpr char kSceneId[] = "test/grid";
inline constexpr float kRoom = 4.f;

inline model::ModelConfig TinyModel() {
  model::ModelConfig c;
  c.image_height = 32;
  c.image_width = 32;
  c.conv_channels = {4, 8};
  c.feature_dim = 16;
  c.vocab_size = 16;
  c.max_instruction_tokens = 8;
  c.embed_dim = 8;
  c.instruction_hidden = 8;
  c.action_embed_dim = 4;
  c.state_hidden = 16;
  c.attention_dim = 8;
  c.head_hidden = 16;
  return c;
}

inline env::RenderConfig SmallRender() {
  env::RenderConfig r;
  r.width = 32;
  r.height = 32;
  return r;
}

class World {
 public:
  World() : cache_("unused-scenes-dir", env::NavMeshConfig{}) {
    scene_ = cache_.Insert(kSceneId, env::RoomGrid(2, 3, kRoom));
  }

  env::SceneCache* cache() { return &cache_; }
  const env::LoadedScene& scene() const { return *scene_; }

  // An episode from the centre of room (r0, c0) to the centre of (r1, c1).
  Episode& AddEpisode(int64_t id, int r0, int c0, int r1, int c1, double yaw = 0) {
    Episode e;
    e.episode_id = id;
    e.scene_id = kSceneId;
    e.start_position = {(c0 + 0.5) * kRoom, 0.0, (r0 + 0.5) * kRoom};
    e.goal_position = {(c1 + 0.5) * kRoom, 0.0, (r1 + 0.5) * kRoom};
    e.start_rotation = env::QuaternionFromYaw(yaw);
    env::NavQuery q(scene_->navmesh);
    const auto a = q.Snap(env::ToFloat(e.start_position));
    const auto b = q.Snap(env::ToFloat(e.goal_position));
    std::vector<Vec3f> path;
    q.Path(a, b, &path);
    e.start_position = env::ToDouble(a.position);
    e.goal_position = env::ToDouble(b.position);
    e.geodesic_distance = q.GeodesicDistance(a, b);
    e.reference_path.push_back(e.start_position);
    // Waypoints every ~2 m along the string-pulled path.
    double since = 0;
    for (size_t i = 1; i < path.size(); ++i) {
      Vec3f p = path[i - 1];
      const Vec3f& t = path[i];
      double seg = std::hypot(t[0] - p[0], t[2] - p[2]);
      while (since + seg >= 2.0) {
        const double f = (2.0 - since) / seg;
        p = {float(p[0] + f * (t[0] - p[0])), t[1], float(p[2] + f * (t[2] - p[2]))};
        seg = std::hypot(t[0] - p[0], t[2] - p[2]);
        since = 0;
        if (std::hypot(p[0] - b.position[0], p[2] - b.position[2]) > 1.0) {
          e.reference_path.push_back(env::ToDouble(p));
        }
      }
      since += seg;
    }
    e.reference_path.push_back(e.goal_position);
    e.instruction_text = "go to the far room";
    e.instruction_tokens = {2, 3, 4, 5, 0, 0};
    env::Env env(scene_->navmesh, env::EnvConfig{});
    env::RecordGroundTruth(&env, &e);
    episodes_[id] = e;
    return episodes_[id];
  }

  EpisodeLookup Lookup() {
    return [this](const std::string& split, int64_t id) -> const Episode& {
      auto it = episodes_.find(id);
      if (it == episodes_.end()) Fail("no episode {} in split '{}'", id, split);
      return it->second;
    };
  }

  std::shared_ptr<const env::LoadedScene> shared_scene() const { return scene_; }

 private:
  env::SceneCache cache_;
  std::shared_ptr<const env::LoadedScene> scene_;
  std::map<int64_t, Episode> episodes_;
};

inline Task MakeTask(uint64_t id, int64_t episode, Protocol p, uint64_t seed = 7) {
  Task t;
  t.task_id = id;
  t.split = "train";
  t.episode_id = episode;
  t.protocol = p;
  t.seed = seed;
  return t;
}

}  // namespace budvln::actors::testing
