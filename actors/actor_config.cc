#include "actors/actor_config.h"

namespace budvln::actors {

const config::Section<ActorConfig>& ActorConfigSection() {
  using C = ActorConfig;
  static const auto* section =
      &(new config::Section<C>("actors"))
           ->Key("in_process", &C::in_process,
                 "Actors that `budvln train` runs as threads of its own process",
                 {.min = 1, .max = 64})
           .Key("external", &C::external,
                "false: `budvln train` and its in-process actors meet over an in-memory transport "
                "private to the process (no network; transport.* unused); true: over transport.*, "
                "so `budvln actor` processes can join the run too")
           .Key("join", &C::join,
                "The run a `budvln actor` process serves: the learner's run.name or its 32-hex run "
                "id (both printed by `budvln learner`); empty: the first learner heard on the "
                "domain. An actor never switches runs")
           .Key(
               "join_wait_seconds", &C::join_wait_seconds,
               "How long `budvln actor` waits to hear the learner of the run it joins (0: forever)",
               {.min = 0})
           .Key("envs", &C::envs, "M: env copies per actor, stepped with one batched policy call",
                {.min = 1, .max = 1024})
           .Key("threads", &C::threads, "Threads per actor (render, env stepping, inference)",
                {.min = 1, .max = 256})
           .Key("inference_block", &C::inference_block,
                "Rows per batched policy call; envs are stepped in blocks of this size so "
                "results do not depend on actors.envs",
                {.min = 1, .max = 1024})
           .Key("help_groups", &C::help_groups,
                "Idle env copies sample members of another copy's GRPO group (same rollouts, "
                "shorter rounds)")
           .Key("heartbeat_seconds", &C::heartbeat_seconds, "Interval of status heartbeats",
                {.min = 0.01})
           .Key("task_wait_seconds", &C::task_wait_seconds,
                "How long an idle actor waits for a task before checking other topics",
                {.min = 0.001});
  return *section;
}

}  // namespace budvln::actors
