// Rollouts that answer a task the way the inbox accepts (RolloutInbox's
// shape checks), for tests of the learner's side without actors.
#pragma once

#include "core/records.h"

namespace budvln::learner::testing {

// `steps` forward steps (labelled with action 1 when `labelled`) over
// 8-wide constant frame features, sampled at `temperature`.
inline Trajectory FeatureTrajectory(int steps, bool labelled, float temperature = 0.4f) {
  Trajectory t;
  t.steps.resize(static_cast<size_t>(steps));
  for (auto& s : t.steps) {
    s.action = Action::kForward;
    if (labelled) s.label = 1;
  }
  t.observations.kind = ObsKind::kFeatures;
  t.observations.dim = 8;
  t.observations.features.assign(static_cast<size_t>(steps) * 8, 0.5f);
  t.temperature = temperature;
  return t;
}

// A GRO task's group: t.group_size trajectories of 5 steps at the task's
// temperature, produced by weights `version`.
inline Rollout GroupAnswer(const Task& t, uint64_t version) {
  Rollout r;
  r.task_id = t.task_id;
  r.actor_id = t.actor_id;
  r.split = t.split;
  r.episode_id = t.episode_id;
  r.policy_version = version;
  r.kind = RolloutKind::kGroup;
  for (int i = 0; i < t.group_size; ++i) {
    r.trajectories.push_back(FeatureTrajectory(5, false, t.temperature));
  }
  return r;
}

}  // namespace budvln::learner::testing
