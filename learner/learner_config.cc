#include "learner/learner_config.h"

#include "core/error.h"

namespace budvln::learner {

Method MethodFromName(const std::string& name) {
  if (name == "il") return Method::kIl;
  if (name == "dagger") return Method::kDagger;
  if (name == "budvln") return Method::kBudvln;
  if (name == "rect_only") return Method::kRectOnly;
  if (name == "grpo_only") return Method::kGrpoOnly;
  Fail("learner.method: unknown method '{}'", name);
}

const char* MethodName(Method m) {
  switch (m) {
    case Method::kIl:
      return "il";
    case Method::kDagger:
      return "dagger";
    case Method::kBudvln:
      return "budvln";
    case Method::kRectOnly:
      return "rect_only";
    case Method::kGrpoOnly:
      return "grpo_only";
  }
  return "?";
}

Protocol ProtocolOf(Method m) {
  switch (m) {
    case Method::kIl:
      return Protocol::kDemo;
    case Method::kDagger:
      return Protocol::kDagger;
    default:
      return Protocol::kGro;
  }
}

const config::Section<LearnerConfig>& LearnerConfigSection() {
  using C = LearnerConfig;
  static const auto* section =
      &(new config::Section<C>("learner"))
           ->Key("method", &C::method, "Training method: il, dagger, budvln, rect_only, grpo_only",
                 {.choices = {"il", "dagger", "budvln", "rect_only", "grpo_only"}})
           .Key("instructions_per_update", &C::instructions_per_update,
                "K: instructions (tasks) per optimizer step", {.min = 1, .max = 4096})
           .Key("group_size", &C::group_size, "G: trajectories of a GRPO group, probe included",
                {.min = 2, .max = 64})
           .Key("temperature", &C::temperature,
                "Sampling temperature of group members (the paper: 0.4; the public code: 0.5); "
                "the actors record every member's behaviour log-probabilities, the greedy "
                "probe's too, at it",
                {.min = 0.01, .max = 10})
           .Key("max_policy_lag", &C::max_policy_lag,
                "Rollouts older than current - lag versions are dropped (0: synchronous rounds)",
                {.min = 0, .max = 1000})
           .Key("max_batch_trajectories", &C::max_batch_trajectories,
                "Trajectories per forward/backward chunk", {.min = 1, .max = 4096})
           .Key("explode_grad_norm", &C::explode_grad_norm,
                "An update whose gradient norm exceeds this is rejected", {.min = 0})
           .Key("success_bonus", &C::success_bonus, "GRPO reward: C_succ", {.min = 0})
           .Key("spl_weight", &C::spl_weight, "GRPO reward: lambda (weight of SPL)", {.min = 0})
           .Key("distance_cost", &C::distance_cost,
                "GRPO reward: C_dist per metre of remaining geodesic distance", {.min = 0})
           .Key("clip_epsilon", &C::clip_epsilon, "GRPO clipped surrogate epsilon",
                {.min = 0, .max = 1})
           .Key("kl_beta", &C::kl_beta, "GRPO: weight of KL(pi || pi_ref)", {.min = 0})
           .Key("entropy_coef", &C::entropy_coef,
                "GRPO: weight of an entropy bonus, the loss minus entropy_coef * the policy's "
                "entropy per step (paper: none, 0; the public code: 0.02)",
                {.min = 0})
           .Key("ratio_temperature", &C::ratio_temperature,
                "GRPO: temperature of both policies in the ratio rho = pi(a) / pi_behaviour(a); 0: "
                "the temperature the group was sampled at (learner.temperature), at which the "
                "actors record the behaviour log-probabilities, so rho = 1 before the first "
                "step; another value converts the recorded ones exactly (the paper does not say; "
                "the public code uses none, i.e. 1, with placeholder behaviour values)",
                {.min = 0, .max = 10})
           .Key("kl_temperature", &C::kl_temperature,
                "GRPO: temperature of both policies in KL(pi || pi_ref) (1: the policies "
                "themselves, as the paper writes it; the public code has no KL term)",
                {.min = 0.01, .max = 10})
           .Key("rect_alpha", &C::rect_alpha,
                "Rectification loss scale alpha (paper: 1.0; the public code has none)", {.min = 0})
           .Key("rect_start", &C::rect_start,
                "Rectification: weight of the first oracle step after the rollback point, "
                "w_t = max(rect_floor, rect_start * rect_decay^t) (paper: 1.0; the public code's "
                "scripts: 1.0)",
                {.min = 0})
           .Key("rect_decay", &C::rect_decay,
                "Rectification weight decay per step from the rollback point (the paper decays "
                "exponentially but gives no rate: 0.95 is ours; the public code decays from its "
                "start weight to 1.0 at the last step, so with its start of 1.0 every weight is 1)",
                {.min = 0, .max = 1})
           .Key("rect_floor", &C::rect_floor,
                "Rectification: the least weight of a continuation step (paper: none, 0; the "
                "public code's weights end at 1.0)",
                {.min = 0})
           .Key("rect_stop_weight", &C::rect_stop_weight,
                "Rectification: weight of the oracle's STOP step; negative: its decayed weight "
                "like any other step (the paper's rule, kept: with decay 0.95 a STOP 40 steps "
                "after the rollback weighs 0.13; the public code gives it the last weight, 1.0)",
                {.min = -1})
           .Key("rect_combine", &C::rect_combine,
                "Rectification: sum the weighted terms (paper Eq. 7) or take their mean over the "
                "continuation's steps (the public code averages)",
                {.choices = {"sum", "mean"}})
           .Key("inflection_weight", &C::inflection_weight,
                "IL/DAgger: weight of steps where the expert action changes", {.min = 0})
           .Key("dagger_p", &C::dagger_p,
                "DAgger: beta = p^(i+1) at iteration i = 0, 1, ... (the oracle acts with "
                "probability beta; p = 0.75 as VLN-CE, which uses p^i: its iteration 0 collects "
                "pure expert data, which the IL checkpoint fine-tuning starts from was already "
                "trained on, so here iteration 0 mixes in the policy)",
                {.min = 0, .max = 1})
           .Key("dagger_expert", &C::dagger_expert,
                "DAgger: who labels every visited state and acts with probability beta: goal, the "
                "shortest path to the goal from where the agent is (VLN-CE's DAgger), or "
                "waypoints, the oracle that follows the reference path's remaining waypoints "
                "first (with beta = 1 it reproduces the demonstrations)",
                {.choices = {"goal", "waypoints"}})
           .Key("dagger_iterations", &C::dagger_iterations,
                "DAgger: iterations (collect, aggregate, retrain); learner.updates is not used",
                {.min = 0})
           .Key("dagger_episodes_per_iteration", &C::dagger_episodes_per_iteration,
                "DAgger: episodes collected per iteration", {.min = 1})
           .Key("dagger_epochs", &C::dagger_epochs,
                "DAgger: training epochs over the aggregate after each iteration (batches of "
                "learner.instructions_per_update trajectories)",
                {.min = 1})
           .Key("dagger_memory_mb", &C::dagger_memory_mb,
                "DAgger: memory budget of the aggregated dataset (MB, encoded rollouts; the "
                "oldest are evicted beyond it)",
                {.min = 1})
           .Key("updates", &C::updates, "Optimizer steps of the fine-tuning run", {.min = 0})
           .Key("publish_every", &C::publish_every, "Updates between weight broadcasts", {.min = 1})
           .Key("eval_every", &C::eval_every,
                "Updates between evaluations (0: evaluate only at the end)", {.min = 0})
           .Key("checkpoint_every", &C::checkpoint_every,
                "Updates between run checkpoints (the run state --resume continues from)",
                {.min = 1})
           .Key("lease_seconds", &C::lease_seconds, "A task not answered within this is re-issued",
                {.min = 0.1})
           .Key("actor_timeout_seconds", &C::actor_timeout_seconds,
                "An actor silent this long is gone: its tasks are re-issued at once "
                "(keep above actors.heartbeat_seconds)",
                {.min = 0.1})
           .Key("wait_for_actors_seconds", &C::wait_for_actors_seconds,
                "A round of `budvln train`/`pretrain`/`eval` with no live actor fails after this "
                "(`budvln learner` waits for actors as long as it takes)",
                {.min = 0.1});
  return *section;
}

GrpoParams GrpoParamsOf(const LearnerConfig& c) {
  GrpoParams p;
  p.success_bonus = c.success_bonus;
  p.spl_weight = c.spl_weight;
  p.distance_cost = c.distance_cost;
  p.clip_epsilon = c.clip_epsilon;
  p.kl_beta = c.kl_beta;
  p.entropy_coef = c.entropy_coef;
  p.ratio_temperature = c.ratio_temperature;
  p.kl_temperature = c.kl_temperature;
  return p;
}

RectParams RectParamsOf(const LearnerConfig& c) {
  RectParams p;
  p.alpha = c.rect_alpha;
  p.start = c.rect_start;
  p.decay = c.rect_decay;
  p.floor = c.rect_floor;
  p.stop_weight = c.rect_stop_weight;
  p.combine = c.rect_combine == "mean" ? RectParams::Combine::kMean : RectParams::Combine::kSum;
  return p;
}

}  // namespace budvln::learner
