// `budvln transport probe`: what is on a DDS domain (for debugging a cluster).
// Joins the domain as a participant without endpoints, listens for a while,
// and lists the participants, the runs present (from the partitions of their
// endpoints, transport.h) with each run's learner and actors, the actors not
// yet bound to a run, and the topics the endpoints use.
//
// Thread safety: reentrant; blocks the caller for `listen`.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "transport/transport.h"

namespace budvln::transport {

struct ProbeTopic {
  std::string name, type;
  int writers = 0, readers = 0;
};
struct ProbeParticipant {
  std::string guid, name;
};
// One run on the domain: its learner (the participant writing its tasks)
// and its actors (those writing its heartbeats), by participant name.
struct ProbeRun {
  RunId id;
  std::vector<std::string> learners, actors;  // sorted
};
struct ProbeResult {
  std::vector<ProbeParticipant> participants;  // other participants, sorted by name
  std::vector<ProbeRun> runs;                  // sorted by id
  std::vector<std::string> unbound;            // listening for any run (sorted names)
  std::vector<ProbeTopic> topics;              // sorted by name
};

// Throws Error like Transport::Create (backend must be "dds").
ProbeResult ProbeDomain(const TransportConfig& config, std::chrono::milliseconds listen);

// Human-readable table of a probe result.
std::string FormatProbe(const ProbeResult& result, int domain_id);

}  // namespace budvln::transport
