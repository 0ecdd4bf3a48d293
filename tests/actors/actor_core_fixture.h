// The ActorCore test fixture, shared by the plain and the concurrent tests.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "actor_fixture.h"
#include "actors/actor_core.h"

namespace budvln::actors {

using testing::MakeTask;
using testing::World;

class ActorCoreTest : public ::testing::Test {
 protected:
  ActorCoreTest() {
    world_.AddEpisode(1, 0, 0, 1, 2);
    world_.AddEpisode(2, 1, 0, 0, 2, 1.0);
    world_.AddEpisode(3, 0, 1, 1, 0, -2.0);
    world_.AddEpisode(4, 1, 1, 0, 0, 3.0);
  }

  // `inputs`: what the policy sees (model.inputs).
  std::unique_ptr<ActorCore> Make(int envs, const model::Threads* threads,
                                  const std::string& inputs = "rgb") {
    ActorConfig c;
    c.envs = envs;
    auto model = testing::TinyModel();
    model.inputs = inputs;
    return std::make_unique<ActorCore>(c, model, env::EnvConfig{}, testing::SmallRender(),
                                       TriggerConfig{}, world_.Lookup(), world_.cache(), threads);
  }

  std::vector<Task> Tasks(Protocol p, ObsKind record = ObsKind::kPixels) {
    std::vector<Task> tasks;
    for (int i = 0; i < 6; ++i) {
      Task t = MakeTask(100 + i, 1 + i % 4, p, 1000 + i);
      t.route = GroRoute::kAlwaysGroup;  // an untrained policy never succeeds
      t.group_size = 3;
      t.dagger_beta = 0.5f;
      t.observations = record;
      t.temperature = p == Protocol::kEval ? 0.f : 0.7f;
      tasks.push_back(t);
    }
    return tasks;
  }

  World world_;
  model::Threads one_{1}, two_{2};
};

}  // namespace budvln::actors
