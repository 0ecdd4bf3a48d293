// EpisodeRunner: one env copy running one task's protocol, as a resumable
// state machine driven one step at a time by the actor's shared step loop
// (actor_core.h), so M runners at different phases share one batched policy
// call per step.
//
//   Demo    oracle follows the reference waypoints; every step labelled
//   GRO     probe (greedy, triggers watched)
//             |-- succeeded, route adaptive / always group
//             |     -> G-1 members sampled at the task temperature from the
//             |        start -> one kGroup rollout, the probe first. Members
//             |        not yet started can be claimed by idle runners
//             |        (BeginHelper); the owner waits for them, then
//             |        assembles the group in member order
//             |-- failed (or route never-group and it succeeded: kEval, nothing to train)
//                   -> anchor: the state where the furthest reference waypoint
//                      was first reached; the oracle is tried from it (dry run,
//                      no rendering), falling back to earlier waypoints, then the
//                      start -> restore, oracle continuation through the
//                      remaining waypoints to the goal -> one kRectification
//                      rollout: probe prefix up to the anchor + continuation
//   DAgger  execute the oracle's action with probability beta, else the
//           policy's sample; every visited state labelled with the expert's
//           action (Task::expert): the shortest path to the goal (VLN-CE), or
//           the oracle following the reference waypoints (beta = 1: the demo)
//   Eval    greedy (temperature 0) or sampled decoding to STOP or the step limit
//
// Per tick the caller asks pose() (to render), wants_policy() (to include
// this runner's row in the batched Step, resetting it first when
// policy_reset_pending()), then calls Advance() with the frame, features and
// logits of this runner. A rollout depends only on the task (its seed), the
// episode and the weights: every random draw comes from Rng streams of the
// task seed.
//
// Thread safety: one runner is used by one thread at a time; runners share
// only immutable things (the scene, its navmesh, the episode). Helping
// (BeginHelper, HandOver) touches two runners: the caller serialises it
// with every other use of both (ActorCore does it between its parallel
// loops).
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "actors/probe_monitor.h"
#include "core/records.h"
#include "core/rng.h"
#include "env/env.h"
#include "env/oracle.h"
#include "env/scene_cache.h"

namespace budvln::actors {

// What a runner counted (added into the actor's counters).
struct RunnerCounters {
  uint64_t env_steps = 0;     // actions taken in rendered steps
  uint64_t oracle_steps = 0;  // actions chosen by the oracle (dry runs included)
  uint64_t episodes = 0;      // trajectories finished
  uint64_t groups = 0, rectifications = 0, nothing_to_train = 0;
  std::array<uint64_t, kNumEndReasons> probe_ends{};  // how probes ended
  uint64_t anchor_fallbacks = 0;                      // anchors the oracle could not proceed from
  uint64_t helped_members = 0;                        // other runners' group members sampled
};

// Its field list (core/records.h): ActorCore sums its runners' counters
// over it.
template <typename F, typename... R>
requires(sizeof...(R) > 0 &&
         (RecordOf<R, RunnerCounters> && ...)) constexpr void ForEachField(F&& f, R&... r) {
  f(Field{"env_steps", true}, r.env_steps...);
  f(Field{"oracle_steps", true}, r.oracle_steps...);
  f(Field{"episodes", true}, r.episodes...);
  f(Field{"groups", true}, r.groups...);
  f(Field{"rectifications", true}, r.rectifications...);
  f(Field{"nothing_to_train", true}, r.nothing_to_train...);
  f(Field{"probe_ends", true, EndReasonAt}, r.probe_ends...);
  f(Field{"anchor_fallbacks", true}, r.anchor_fallbacks...);
  f(Field{"helped_members", true}, r.helped_members...);
}

struct TickInput {
  // The frame at pose() as the policy sees it (model.inputs): RGB HWC
  // (height * width * 3) and depth (height * width, model::DepthToWire),
  // each null when not seen.
  const uint8_t* pixels = nullptr;
  const uint16_t* depth = nullptr;
  const float* features = nullptr;  // [feature_dim] when the task records features
  const float* logits = nullptr;    // [4] when wants_policy() was true
};

class EpisodeRunner {
 public:
  // Frames are height x width RGB; features have feature_dim values. What a
  // training rollout records per step is the task's `observations`.
  EpisodeRunner(const env::EnvConfig& env_config, const TriggerConfig& triggers, int height,
                int width, int feature_dim);

  // Starts `task` on `episode` in `scene` (its navmesh). Throws Error when
  // the episode cannot be reset (start or goal off the navmesh).
  void Begin(const Task& task, const Episode& episode,
             std::shared_ptr<const env::LoadedScene> scene);

  // True when the running task records features (the core must encode).
  bool records_features() const { return active() && task_.observations == ObsKind::kFeatures; }
  // Stepped this tick (rendered, maybe given logits, advanced).
  bool active() const {
    return phase_ != Phase::kIdle && phase_ != Phase::kFinished &&
           phase_ != Phase::kWaitingForMembers && phase_ != Phase::kHelperDone;
  }
  bool finished() const { return phase_ == Phase::kFinished; }
  // Holds a task, a helped member or a finished rollout: cannot Begin.
  bool occupied() const { return phase_ != Phase::kIdle; }

  // Group members of this runner's task that no runner has started yet.
  int unclaimed_members() const;
  // Starts the next unclaimed member of `owner`'s group on this (idle)
  // runner, with the owner's task, episode and scene.
  void BeginHelper(EpisodeRunner* owner);
  // A helped member has ended: hands its trajectory to the owner (which may
  // then finish its group) and becomes idle. True if there was one.
  bool HandOver();
  const std::string& scene_id() const { return scene_->scene_id; }
  const env::LoadedScene& scene() const { return *scene_; }
  Pose pose() const { return env_->PoseRecord(); }
  const Task& task() const { return task_; }
  const Episode& episode() const { return *episode_; }

  // This tick's action needs the policy's logits.
  bool wants_policy() const;
  // The policy row must be reset (a new policy-driven trajectory starts);
  // call policy_reset_done() after resetting it with the episode's tokens.
  bool policy_reset_pending() const { return policy_reset_pending_; }
  void policy_reset_done() { policy_reset_pending_ = false; }

  // One step: records the observation, chooses and executes the action.
  // Returns the action executed.
  Action Advance(const TickInput& in);

  // The finished rollout (policy_version and actor_id left for the
  // caller); the runner becomes idle.
  Rollout TakeRollout();

  const RunnerCounters& counters() const { return counters_; }

 private:
  enum class Phase {
    kIdle,
    kProbe,
    kGroupMember,
    kWaitingForMembers,  // every member claimed, some still run elsewhere
    kHelperMember,       // sampling member member_ of owner_'s group
    kHelperDone,         // that member ended: HandOver() delivers it
    kContinuation,
    kDagger,
    kDemo,
    kEval,
    kFinished
  };
  struct Anchor {
    int waypoint = 0;  // reference point index (0: the start)
    int steps = 0;     // probe actions taken when it was first reached
    env::EnvState state;
  };

  void StartTrajectory(float temperature, bool policy_driven);
  void Record(const TickInput& in, Action action, const std::array<float, kNumActions>& logprobs,
              uint8_t label);
  void FinishTrajectory(EndReason reason);
  Trajectory EndTrajectory(EndReason reason);  // metrics filled, counted
  void EndProbe(std::optional<EndReason> trigger);
  void StartMember();
  void NextMemberOrWait();  // the own member ended: claim the next, or wait
  void CompleteGroupIfDone();
  void StartRectification();
  bool OracleReachesGoal(const Anchor& anchor);
  void Finish(RolloutKind kind);
  std::array<float, kNumActions> LogProbs(const float* logits, float temperature) const;

  env::EnvConfig env_config_;
  TriggerConfig trigger_config_;
  int height_, width_, feature_dim_;

  Phase phase_ = Phase::kIdle;
  Task task_;
  const Episode* episode_ = nullptr;
  std::shared_ptr<const env::LoadedScene> scene_;
  std::unique_ptr<env::Env> env_;
  std::optional<env::WaypointOracle> oracle_;
  std::optional<ProbeMonitor> monitor_;
  std::vector<Anchor> anchors_;
  Rng rng_;
  bool policy_reset_pending_ = false;
  int member_ = 0;  // group member being sampled (1..G-1)
  // The owner's group: trajectories by member index (0: the probe) and the
  // next member nobody has started.
  std::vector<std::optional<Trajectory>> members_;
  int next_claim_ = 0;
  EpisodeRunner* owner_ = nullptr;  // helping: whose group

  Trajectory current_;
  Rollout rollout_;
  RunnerCounters counters_;
};

}  // namespace budvln::actors
