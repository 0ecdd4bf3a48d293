// The actor's config keys ("actors.*"), declared once. How each task is run
// (protocol, temperature, group size, route) travels with the task; these
// keys are about the actor process itself.
#pragma once

#include <string>

#include "core/config.h"

namespace budvln::actors {

struct ActorConfig {
  int in_process = 2;  // actors `budvln train` runs as threads of its own process
  // false: `budvln train` and its in-process actors meet over the in-memory
  // transport, private to the process (no network, no DDS; transport.* is
  // not used); true: over transport.*, so `budvln actor` processes can join.
  bool external = false;
  // The run a `budvln actor` process serves: its run.name, or its 32-hex
  // run id (`budvln learner` prints both); empty: the first learner heard.
  std::string join;
  // How long `budvln actor` waits for the learner of the run it joins
  // before giving up (0: forever).
  double join_wait_seconds = 0;
  int envs = 8;     // M: env copies stepped together, one batched policy call per step
  int threads = 1;  // threads of this actor (render, env stepping and inference)
  // Rows of one batched policy call. The M envs are stepped in blocks of
  // exactly this many rows (the last one padded), so the floating-point work
  // for a row, and hence a rollout, never depends on M.
  int inference_block = 8;
  // Idle env copies sample members of another copy's GRPO group, so a group
  // takes about two episode lengths instead of G. Rollouts are the same
  // bitwise (a member depends only on its task, index and the weights).
  bool help_groups = true;
  double heartbeat_seconds = 1.0;   // status interval
  double task_wait_seconds = 0.05;  // how long an idle actor blocks on the task topic
};
const config::Section<ActorConfig>& ActorConfigSection();

}  // namespace budvln::actors
