// The learner's door for rollouts: every rollout that arrives is checked
// against the task it answers before it can reach an objective.
//
//   Offer(rollout) -> kAccepted      first valid answer to a leased task
//                     kUnknownTask   no such task is outstanding (never issued,
//                                    or from a previous learner run)
//                     kDuplicate     the task is no longer outstanding: it was
//                                    already answered (a lease re-issued after
//                                    an actor looked dead), or it was issued
//                                    before the checkpoint a learner resumed
//                     kStale         produced by weights outside
//                                    [current - max_policy_lag, current]
//                     kMalformed     does not fit its task (kind, episode,
//                                    group size, prefix, labels, lengths)
//
// Transport has already checked sizes and finite numbers; this checks meaning.
// Rejected rollouts are counted by verdict and the first few reasons logged;
// a rejected stale rollout's task stays outstanding (its lease expires and it
// is re-issued), so a rejection never loses a task.
//
// Thread safety: not thread-safe; owned by the learner loop.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/records.h"
#include "learner/task_scheduler.h"

namespace budvln::learner {

struct InboxConfig {
  int max_policy_lag = 1;  // accept rollouts from versions >= current - lag
  int max_steps = 500;     // step limit of an episode (+1 for the rectification's joins)
  // The model's inputs, when known (0: not checked): frames of
  // frame_height x frame_width, features of feature_dim floats; with
  // frame_height set, frames carry RGB exactly when frame_rgb and depth
  // exactly when frame_depth (model.inputs).
  int frame_height = 0, frame_width = 0, feature_dim = 0;
  bool frame_rgb = true, frame_depth = false;
};

enum class Verdict : uint8_t { kAccepted, kUnknownTask, kDuplicate, kStale, kMalformed };
inline constexpr int kNumVerdicts = 5;
const char* VerdictName(Verdict v);

// The rollout kinds a protocol may answer with.
bool KindFitsProtocol(RolloutKind kind, Protocol protocol);

// Why `rollout` does not fit `task`, or "" if it does.
std::string CheckRolloutShape(const Rollout& rollout, const Task& task, const InboxConfig& config);

class RolloutInbox {
 public:
  RolloutInbox(const InboxConfig& config, TaskScheduler* scheduler);

  // Checks the rollout; on kAccepted marks its task complete. `why` receives
  // the reason for kMalformed.
  Verdict Offer(const Rollout& rollout, uint64_t current_version, std::string* why = nullptr);

  uint64_t count(Verdict v) const { return counts_[static_cast<int>(v)]; }

 private:
  InboxConfig config_;
  TaskScheduler* scheduler_;  // not owned
  std::array<uint64_t, kNumVerdicts> counts_{};
};

}  // namespace budvln::learner
