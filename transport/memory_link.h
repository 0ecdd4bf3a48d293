// The in-memory twin of the DDS transport: Links attached to the same domain
// id of one process exchange messages through process-wide queues, with the
// semantics of topics.h (what DDS gives the same topic):
//
//   writer --Write--> [ per-reader queue ] --Take--> reader
//                      keep-all:  a writer with `depth` messages not yet taken
//                                 by some reader blocks (back-pressure)
//                      keep-last: a queue of `depth` drops its oldest message
//   transient-local: each writer keeps its newest `depth` messages and hands
//                    them to readers that join later
//
// Different domain ids never see each other; within a domain, endpoints meet
// only when their partitions match (link.h). Messages are shared immutably
// between readers (one copy per write, one per take). Nothing is chunked, so
// incomplete() is always 0.
//
// Thread safety: as link.h. Internally one mutex per (domain, topic) guards
// its queues; Write and Take wait on condition variables.
#pragma once

#include <memory>

#include "transport/link.h"

namespace budvln::transport {

// Attaches to the in-process domain `domain_id` (created on first use, gone
// when the last Link and endpoint of it are destroyed).
std::unique_ptr<Link> MakeMemoryLink(int domain_id);

}  // namespace budvln::transport
