#include "learner/rollout_inbox.h"

#include <spdlog/fmt/fmt.h>

#include "core/error.h"

namespace budvln::learner {

const char* VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kUnknownTask:
      return "unknown_task";
    case Verdict::kDuplicate:
      return "duplicate";
    case Verdict::kStale:
      return "stale";
    case Verdict::kMalformed:
      return "malformed";
  }
  return "?";
}

bool KindFitsProtocol(RolloutKind kind, Protocol protocol) {
  switch (protocol) {
    case Protocol::kDemo:
      return kind == RolloutKind::kDemo;
    // kEval answers a GRO task that has nothing to train on (a succeeding
    // probe under route never-group, or an episode the oracle cannot solve).
    case Protocol::kGro:
      return kind == RolloutKind::kGroup || kind == RolloutKind::kRectification ||
             kind == RolloutKind::kEval;
    case Protocol::kDagger:
      return kind == RolloutKind::kDagger;
    case Protocol::kEval:
      return kind == RolloutKind::kEval;
  }
  return false;
}

std::string CheckRolloutShape(const Rollout& r, const Task& task, const InboxConfig& config) {
  if (r.episode_id != task.episode_id || r.split != task.split) {
    return fmt::format("answers episode {}/{} but task {} is for {}/{}", r.split, r.episode_id,
                       task.task_id, task.split, task.episode_id);
  }
  if (!KindFitsProtocol(r.kind, task.protocol)) {
    return fmt::format("kind {} does not answer protocol {}", static_cast<int>(r.kind),
                       static_cast<int>(task.protocol));
  }
  const size_t expected_trajectories =
      r.kind == RolloutKind::kGroup ? static_cast<size_t>(task.group_size) : 1;
  // An empty kEval rollout says the actor could not run the task (bad episode).
  const bool could_not_run = r.kind == RolloutKind::kEval && r.trajectories.empty();
  if (!could_not_run && r.trajectories.size() != expected_trajectories) {
    return fmt::format("has {} trajectories, expected {}", r.trajectories.size(),
                       expected_trajectories);
  }
  for (size_t i = 0; i < r.trajectories.size(); ++i) {
    const Trajectory& t = r.trajectories[i];
    const size_t n = t.steps.size();
    const size_t limit = static_cast<size_t>(config.max_steps) * 2;
    if (n == 0 || n > limit) {
      return fmt::format("trajectory {} has {} steps (1..{} allowed)", i, n, limit);
    }
    const bool needs_obs = r.kind != RolloutKind::kEval;
    const auto& o = t.observations;
    if (needs_obs) {
      const size_t plane = static_cast<size_t>(o.height) * o.width;
      const bool matches = o.kind == ObsKind::kPixels
                               ? plane > 0 && (!o.pixels.empty() || !o.depth.empty()) &&
                                     (o.pixels.empty() || o.pixels.size() == plane * 3 * n) &&
                                     (o.depth.empty() || o.depth.size() == plane * n)
                               : o.kind == ObsKind::kFeatures && o.dim > 0 &&
                                     o.features.size() == static_cast<size_t>(o.dim) * n;
      if (!matches) {
        return fmt::format("trajectory {}: observations do not match its {} steps", i, n);
      }
      if (o.kind != task.observations) {
        return fmt::format("trajectory {}: observations of kind {} where the task asked for {}", i,
                           static_cast<int>(o.kind), static_cast<int>(task.observations));
      }
      if (o.kind == ObsKind::kPixels && config.frame_height > 0 &&
          (o.height != config.frame_height || o.width != config.frame_width)) {
        return fmt::format("trajectory {}: frames of {}x{}, the model takes {}x{}", i, o.height,
                           o.width, config.frame_height, config.frame_width);
      }
      if (o.kind == ObsKind::kPixels && config.frame_height > 0 &&
          (o.pixels.empty() == config.frame_rgb || o.depth.empty() == config.frame_depth)) {
        const auto seen = [](bool rgb, bool depth) {
          return rgb && depth ? "RGB and depth" : rgb ? "RGB only" : "depth only";
        };
        return fmt::format("trajectory {}: frames of {}, the model sees {}", i,
                           seen(!o.pixels.empty(), !o.depth.empty()),
                           seen(config.frame_rgb, config.frame_depth));
      }
      if (o.kind == ObsKind::kFeatures && config.feature_dim > 0 && o.dim != config.feature_dim) {
        return fmt::format("trajectory {}: {} features per step, the model takes {}", i, o.dim,
                           config.feature_dim);
      }
    }
    for (size_t s = 0; s < n; ++s) {
      if (static_cast<int>(t.steps[s].action) >= kNumActions) {
        return fmt::format("trajectory {} step {}: action out of range", i, s);
      }
    }
    const bool labelled = r.kind == RolloutKind::kDagger || r.kind == RolloutKind::kDemo;
    for (size_t s = 0; s < n; ++s) {
      const bool in_continuation =
          r.kind == RolloutKind::kRectification && static_cast<int>(s) >= r.prefix_length;
      const uint8_t label = t.steps[s].label;
      if ((labelled || in_continuation) && label >= kNumActions) {
        return fmt::format("trajectory {} step {}: missing expert label", i, s);
      }
    }
    if (r.kind == RolloutKind::kGroup && t.temperature <= 0.f) {
      return fmt::format("group trajectory {} has no sampling temperature", i);
    }
  }
  if (r.kind == RolloutKind::kRectification) {
    const int n = static_cast<int>(r.trajectories[0].steps.size());
    if (r.prefix_length < 0 || r.prefix_length >= n) {
      return fmt::format("prefix_length {} outside [0, {})", r.prefix_length, n);
    }
  } else if (r.prefix_length != 0) {
    return "prefix_length set on a rollout that is not a rectification";
  }
  return "";
}

RolloutInbox::RolloutInbox(const InboxConfig& config, TaskScheduler* scheduler)
    : config_(config), scheduler_(scheduler) {
  BUDVLN_CHECK(scheduler_ != nullptr);
}

Verdict RolloutInbox::Offer(const Rollout& rollout, uint64_t current_version, std::string* why) {
  auto verdict = [&](Verdict v) {
    ++counts_[static_cast<int>(v)];
    return v;
  };
  const Task* task = scheduler_->Find(rollout.task_id);
  if (task == nullptr) {
    // Either never issued or already completed; the scheduler's task ids only
    // grow, so an id below the next one was issued.
    return verdict(rollout.task_id < scheduler_->position().next_task_id ? Verdict::kDuplicate
                                                                         : Verdict::kUnknownTask);
  }
  const uint64_t lag = static_cast<uint64_t>(config_.max_policy_lag);
  if (rollout.policy_version > current_version || rollout.policy_version + lag < current_version) {
    return verdict(Verdict::kStale);
  }
  const std::string problem = CheckRolloutShape(rollout, *task, config_);
  if (!problem.empty()) {
    if (why != nullptr) *why = problem;
    return verdict(Verdict::kMalformed);
  }
  BUDVLN_CHECK(scheduler_->Complete(rollout.task_id));
  return verdict(Verdict::kAccepted);
}

}  // namespace budvln::learner
