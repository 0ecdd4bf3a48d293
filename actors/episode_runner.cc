#include "actors/episode_runner.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"
#include "model/distributions.h"

namespace budvln::actors {

EpisodeRunner::EpisodeRunner(const env::EnvConfig& env_config, const TriggerConfig& triggers,
                             int height, int width, int feature_dim)
    : env_config_(env_config),
      trigger_config_(triggers),
      height_(height),
      width_(width),
      feature_dim_(feature_dim) {}

void EpisodeRunner::Begin(const Task& task, const Episode& episode,
                          std::shared_ptr<const env::LoadedScene> scene) {
  BUDVLN_CHECK(!active()) << "runner is busy";
  BUDVLN_CHECK(task.observations == ObsKind::kPixels || task.observations == ObsKind::kFeatures);
  task_ = task;
  episode_ = &episode;
  if (!env_ || scene_ != scene) env_ = std::make_unique<env::Env>(scene->navmesh, env_config_);
  scene_ = std::move(scene);
  env_->Reset(episode);
  rollout_ = Rollout{};
  rollout_.task_id = task.task_id;
  rollout_.split = task.split;
  rollout_.episode_id = task.episode_id;
  anchors_.clear();
  oracle_.reset();
  monitor_.reset();
  member_ = 0;
  members_.clear();
  next_claim_ = 0;
  owner_ = nullptr;
  switch (task.protocol) {
    case Protocol::kDemo:
      phase_ = Phase::kDemo;
      oracle_.emplace(env_.get(), episode.reference_path, 1);
      StartTrajectory(1.f, /*policy_driven=*/false);
      break;
    case Protocol::kGro:
      phase_ = Phase::kProbe;
      monitor_.emplace(trigger_config_, episode.reference_path);
      monitor_->Start(env_->PoseRecord().position, env_->pose().yaw, env_->distance_to_goal());
      anchors_.push_back({0, 0, env_->SaveState()});
      StartTrajectory(task.temperature > 0 ? task.temperature : 1.f, true);
      break;
    case Protocol::kDagger:
      phase_ = Phase::kDagger;
      rng_ = Rng::Stream(task.seed, "dagger");
      // The goal expert needs no state; the waypoint oracle follows the
      // reference path, so with beta = 1 it reproduces the demonstration.
      if (task.expert == Expert::kWaypoints) oracle_.emplace(env_.get(), episode.reference_path, 1);
      StartTrajectory(task.temperature > 0 ? task.temperature : 1.f, true);
      break;
    case Protocol::kEval:
      phase_ = Phase::kEval;
      rng_ = Rng::Stream(task.seed, "eval");
      StartTrajectory(task.temperature > 0 ? task.temperature : 1.f, true);
      break;
  }
}

void EpisodeRunner::StartTrajectory(float temperature, bool policy_driven) {
  current_ = Trajectory{};
  current_.temperature = temperature;
  const bool keep_obs = task_.protocol != Protocol::kEval;
  current_.observations.kind = keep_obs ? task_.observations : ObsKind::kNone;
  if (keep_obs && task_.observations == ObsKind::kPixels) {
    current_.observations.height = height_;
    current_.observations.width = width_;
  } else if (keep_obs) {
    current_.observations.dim = feature_dim_;
  }
  current_.positions.push_back(env_->PoseRecord().position);
  policy_reset_pending_ = policy_driven;
}

bool EpisodeRunner::wants_policy() const {
  return phase_ == Phase::kProbe || phase_ == Phase::kGroupMember ||
         phase_ == Phase::kHelperMember || phase_ == Phase::kDagger || phase_ == Phase::kEval;
}

std::array<float, kNumActions> EpisodeRunner::LogProbs(const float* logits,
                                                       float temperature) const {
  std::array<float, kNumActions> out{};
  if (logits != nullptr) model::BehaviourLogProbs(kNumActions, logits, temperature, out.data());
  return out;
}

void EpisodeRunner::Record(const TickInput& in, Action action,
                           const std::array<float, kNumActions>& logprobs, uint8_t label) {
  Step s;
  s.action = action;
  s.logprobs = logprobs;
  s.pose = env_->PoseRecord();
  s.label = label;
  Observations& o = current_.observations;
  if (o.kind == ObsKind::kPixels) {
    BUDVLN_CHECK(in.pixels != nullptr || in.depth != nullptr);
    const size_t plane = size_t(height_) * width_;
    if (in.pixels != nullptr) o.pixels.insert(o.pixels.end(), in.pixels, in.pixels + plane * 3);
    if (in.depth != nullptr) o.depth.insert(o.depth.end(), in.depth, in.depth + plane);
  } else if (o.kind == ObsKind::kFeatures) {
    BUDVLN_CHECK(in.features != nullptr);
    o.features.insert(o.features.end(), in.features, in.features + feature_dim_);
  }
  current_.steps.push_back(s);
}

Action EpisodeRunner::Advance(const TickInput& in) {
  BUDVLN_CHECK(active());
  BUDVLN_CHECK(!policy_reset_pending_) << "reset the policy row before stepping";
  if (wants_policy()) BUDVLN_CHECK(in.logits != nullptr) << "this step needs the policy";
  Action action = Action::kStop;
  uint8_t label = Step::kNoLabel;
  const auto logprobs = LogProbs(in.logits, current_.temperature);
  switch (phase_) {
    case Phase::kProbe:
      action = static_cast<Action>(model::Argmax(kNumActions, in.logits));
      break;
    case Phase::kGroupMember:
    case Phase::kHelperMember:
    case Phase::kEval:
      action = static_cast<Action>(model::SampleCategorical(
          kNumActions, in.logits, phase_ == Phase::kEval ? task_.temperature : current_.temperature,
          &rng_));
      break;
    case Phase::kDagger: {
      label =
          static_cast<uint8_t>(oracle_ ? oracle_->Next(env_.get()) : env::OracleAction(env_.get()));
      ++counters_.oracle_steps;
      // One draw decides who acts, then (for the policy) one draw samples:
      // both always consumed, so the stream does not depend on the outcome.
      const bool oracle_acts = rng_.Bernoulli(task_.dagger_beta);
      const int sampled =
          model::SampleCategorical(kNumActions, in.logits, task_.temperature, &rng_);
      action = oracle_acts ? static_cast<Action>(label) : static_cast<Action>(sampled);
      break;
    }
    case Phase::kDemo:
    case Phase::kContinuation:
      action = oracle_->Next(env_.get());
      label = static_cast<uint8_t>(action);
      ++counters_.oracle_steps;
      break;
    case Phase::kIdle:
    case Phase::kWaitingForMembers:
    case Phase::kHelperDone:
    case Phase::kFinished:
      BUDVLN_CHECK(false);
  }
  Record(in, action, logprobs, label);
  const env::StepResult r = env_->Step(action);
  current_.steps.back().collision = r.collided;
  current_.positions.push_back(env_->PoseRecord().position);
  ++counters_.env_steps;

  if (phase_ == Phase::kProbe) {
    const int before = monitor_->furthest_waypoint();
    const auto trigger =
        monitor_->Observe(static_cast<int>(current_.steps.size()) - 1, action,
                          env_->PoseRecord().position, env_->pose().yaw, r.distance_to_goal);
    if (monitor_->furthest_waypoint() > before && !r.done && !trigger) {
      anchors_.push_back({monitor_->furthest_waypoint(),
                          monitor_->first_reached_at(monitor_->furthest_waypoint()),
                          env_->SaveState()});
    }
    if (trigger || r.done) EndProbe(trigger);
  } else if (r.done && phase_ == Phase::kGroupMember) {
    members_[size_t(member_)] = EndTrajectory(r.reason);
    NextMemberOrWait();
  } else if (r.done && phase_ == Phase::kHelperMember) {
    current_ = EndTrajectory(r.reason);
    phase_ = Phase::kHelperDone;
  } else if (r.done) {
    FinishTrajectory(r.reason);
    switch (phase_) {
      case Phase::kContinuation:
        ++counters_.rectifications;
        Finish(RolloutKind::kRectification);
        break;
      case Phase::kDagger:
        Finish(RolloutKind::kDagger);
        break;
      case Phase::kDemo:
        Finish(RolloutKind::kDemo);
        break;
      case Phase::kEval:
        Finish(RolloutKind::kEval);
        break;
      default:
        BUDVLN_CHECK(false);
    }
  }
  return action;
}

Trajectory EpisodeRunner::EndTrajectory(EndReason reason) {
  current_.metrics = env_->Metrics();
  current_.end_reason = reason;
  ++counters_.episodes;
  return std::exchange(current_, Trajectory{});
}

void EpisodeRunner::FinishTrajectory(EndReason reason) {
  rollout_.trajectories.push_back(EndTrajectory(reason));
}

void EpisodeRunner::EndProbe(std::optional<EndReason> trigger) {
  const EndReason reason = trigger ? *trigger : env_->end_reason();
  const bool success = !trigger && env_->done() && env_->Metrics().success > 0;
  ++counters_.probe_ends[static_cast<int>(reason)];
  rollout_.probe_end = reason;
  const auto route = task_.route;
  if ((success && route != GroRoute::kNeverGroup) || route == GroRoute::kAlwaysGroup) {
    members_.assign(size_t(std::max(1, task_.group_size)), std::nullopt);
    members_[0] = EndTrajectory(reason);  // the probe is the group's first member
    next_claim_ = 1;
    NextMemberOrWait();
  } else if (success) {
    // Rectification only, and the probe needs none: nothing to train on.
    FinishTrajectory(reason);
    rollout_.trajectories.back().observations = Observations{};
    ++counters_.nothing_to_train;
    Finish(RolloutKind::kEval);
  } else {
    StartRectification();
  }
}

void EpisodeRunner::NextMemberOrWait() {
  if (next_claim_ < static_cast<int>(members_.size())) {
    member_ = next_claim_++;
    StartMember();
    return;
  }
  phase_ = Phase::kWaitingForMembers;
  CompleteGroupIfDone();
}

void EpisodeRunner::CompleteGroupIfDone() {
  for (const auto& m : members_) {
    if (!m) return;
  }
  for (auto& m : members_) rollout_.trajectories.push_back(std::move(*m));
  members_.clear();
  ++counters_.groups;
  Finish(RolloutKind::kGroup);
}

int EpisodeRunner::unclaimed_members() const {
  if (phase_ != Phase::kGroupMember) return 0;
  return static_cast<int>(members_.size()) - next_claim_;
}

void EpisodeRunner::BeginHelper(EpisodeRunner* owner) {
  BUDVLN_CHECK(!occupied() && owner != this && owner->unclaimed_members() > 0);
  task_ = owner->task_;
  episode_ = owner->episode_;
  if (!env_ || scene_ != owner->scene_) {
    env_ = std::make_unique<env::Env>(owner->scene_->navmesh, env_config_);
  }
  scene_ = owner->scene_;
  owner_ = owner;
  member_ = owner->next_claim_++;
  // The same start, stream and temperature as the owner's own StartMember.
  env_->Reset(*episode_);
  rng_ = Rng::Stream(task_.seed, "group", static_cast<uint64_t>(member_));
  StartTrajectory(task_.temperature, true);
  phase_ = Phase::kHelperMember;
  ++counters_.helped_members;
}

bool EpisodeRunner::HandOver() {
  if (phase_ != Phase::kHelperDone) return false;
  owner_->members_[size_t(member_)] = std::exchange(current_, Trajectory{});
  if (owner_->phase_ == Phase::kWaitingForMembers) owner_->CompleteGroupIfDone();
  owner_ = nullptr;
  phase_ = Phase::kIdle;
  return true;
}

void EpisodeRunner::StartMember() {
  phase_ = Phase::kGroupMember;
  env_->Reset(*episode_);
  rng_ = Rng::Stream(task_.seed, "group", static_cast<uint64_t>(member_));
  StartTrajectory(task_.temperature, true);
}

bool EpisodeRunner::OracleReachesGoal(const Anchor& anchor) {
  env_->RestoreState(anchor.state);
  env::WaypointOracle oracle(env_.get(), episode_->reference_path,
                             static_cast<size_t>(anchor.waypoint) + 1);
  while (!env_->done()) {
    env_->Step(oracle.Next(env_.get()));
    ++counters_.oracle_steps;
  }
  return env_->Metrics().success > 0;
}

void EpisodeRunner::StartRectification() {
  Trajectory probe = std::move(current_);
  // Furthest anchor first; fall back towards the start.
  const Anchor* chosen = nullptr;
  for (auto it = anchors_.rbegin(); it != anchors_.rend(); ++it) {
    if (OracleReachesGoal(*it)) {
      chosen = &*it;
      break;
    }
    ++counters_.anchor_fallbacks;
  }
  if (chosen == nullptr) {
    // Not even from the start: the episode is unsolvable for the oracle.
    current_ = std::move(probe);
    FinishTrajectory(rollout_.probe_end);
    rollout_.trajectories.back().observations = Observations{};
    ++counters_.nothing_to_train;
    Finish(RolloutKind::kEval);
    return;
  }
  // Keep the probe's own prefix up to the anchor: steps, frames, positions.
  const size_t k = static_cast<size_t>(chosen->steps);
  probe.steps.resize(k);
  Observations& o = probe.observations;
  if (o.kind == ObsKind::kPixels) {
    // RGB, depth or both: whichever the frames carry.
    if (!o.pixels.empty()) o.pixels.resize(k * size_t(height_) * width_ * 3);
    if (!o.depth.empty()) o.depth.resize(k * size_t(height_) * width_);
  }
  if (o.kind == ObsKind::kFeatures) o.features.resize(k * size_t(feature_dim_));
  probe.positions.resize(k + 1);
  rollout_.prefix_length = static_cast<int32_t>(k);

  env_->RestoreState(chosen->state);
  oracle_.emplace(env_.get(), episode_->reference_path, static_cast<size_t>(chosen->waypoint) + 1);
  current_ = std::move(probe);
  current_.temperature = 1.f;
  phase_ = Phase::kContinuation;
  policy_reset_pending_ = false;
}

void EpisodeRunner::Finish(RolloutKind kind) {
  rollout_.kind = kind;
  if (kind != RolloutKind::kRectification) rollout_.prefix_length = 0;
  phase_ = Phase::kFinished;
}

Rollout EpisodeRunner::TakeRollout() {
  BUDVLN_CHECK(finished());
  phase_ = Phase::kIdle;
  return std::move(rollout_);
}

}  // namespace budvln::actors
