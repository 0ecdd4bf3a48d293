// `budvln transport probe`: what is on a DDS domain (for debugging a cluster).
// Joins the domain as a participant without endpoints, listens for a while,
// and lists the participants and the topics their endpoints use.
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
struct ProbeResult {
  std::vector<ProbeParticipant> participants;  // other participants, sorted by name
  std::vector<ProbeTopic> topics;              // sorted by name
};

// Throws Error like Transport::Create (backend must be "dds").
ProbeResult ProbeDomain(const TransportConfig& config, std::chrono::milliseconds listen);

// Human-readable table of a probe result.
std::string FormatProbe(const ProbeResult& result, int domain_id);

}  // namespace budvln::transport
