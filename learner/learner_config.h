// The learner's config keys ("learner.*"), declared once. The method switch
// selects protocols and objectives (docs/design.md: ablations are configuration):
//
//   method      protocol per task   objective per rollout
//   il          Demo                IL (inflection-weighted CE)
//   dagger      DAgger              CE on every visited state
//   budvln      GRO                 GRPO (group) | rectification (exclusive)
//   rect_only   GRO, never group    rectification (a succeeding probe gives
//                                   an empty-loss group: skipped)
//   grpo_only   GRO, always group   GRPO
#pragma once

#include <string>

#include "core/config.h"
#include "core/records.h"
#include "learner/objectives.h"

namespace budvln::learner {

enum class Method { kIl, kDagger, kBudvln, kRectOnly, kGrpoOnly };
Method MethodFromName(const std::string& name);  // throws Error naming learner.method
const char* MethodName(Method m);
Protocol ProtocolOf(Method m);

struct LearnerConfig {
  std::string method = "budvln";
  int instructions_per_update = 8;  // K: tasks (instructions) per optimizer step
  int group_size = 4;               // G
  double temperature = 0.4;         // sampling temperature of group members
  int max_policy_lag = 0;           // 0: synchronous rounds (deterministic)
  int max_batch_trajectories = 32;  // trajectories per forward/backward chunk
  double explode_grad_norm = 1e3;   // reject an update whose gradient norm exceeds this
  // GRPO
  double success_bonus = 2.0;
  double spl_weight = 1.0;
  double distance_cost = 1.0 / 6.0;
  double clip_epsilon = 0.2;
  double kl_beta = 0.04;
  double entropy_coef = 0.0;       // GRPO entropy bonus
  double ratio_temperature = 0.0;  // 0: the group's sampling temperature
  double kl_temperature = 1.0;
  // Rectification (RectParams)
  double rect_alpha = 1.0;
  double rect_start = 1.0;
  double rect_decay = 0.95;
  double rect_floor = 0.0;
  double rect_stop_weight = -1.0;    // < 0: the decayed weight, like any step
  std::string rect_combine = "sum";  // "sum" or "mean"
  // IL / DAgger
  double inflection_weight = 3.2;
  double dagger_p = 0.75;              // beta = p^(iteration + 1)
  std::string dagger_expert = "goal";  // who labels: "goal" (VLN-CE) or "waypoints"
  int dagger_iterations = 4;           // collection + retraining rounds (learner.updates unused)
  int dagger_episodes_per_iteration = 64;
  int dagger_epochs = 2;        // retraining epochs over the aggregate after each iteration
  int dagger_memory_mb = 2048;  // budget of the aggregated dataset
  // Loop
  int updates = 100;
  int publish_every = 1;  // updates between weight broadcasts
  int eval_every = 0;     // updates between evaluations (0: only at the end)
  int checkpoint_every = 25;
  double lease_seconds = 120;
  double actor_timeout_seconds = 10;    // no heartbeat this long: gone, its tasks re-issued
  double wait_for_actors_seconds = 60;  // a round with no live actor fails after this
};
const config::Section<LearnerConfig>& LearnerConfigSection();

GrpoParams GrpoParamsOf(const LearnerConfig& c);
RectParams RectParamsOf(const LearnerConfig& c);

}  // namespace budvln::learner
