#include "actors/actor_config.h"

namespace budvln::actors {

const config::Section<ActorConfig>& ActorConfigSection() {
  using C = ActorConfig;
  static const auto* section =
      &(new config::Section<C>("actors"))
           ->Key("in_process", &C::in_process,
                 "Actors that `budvln train` runs as threads of its own process",
                 {.min = 1, .max = 64})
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
