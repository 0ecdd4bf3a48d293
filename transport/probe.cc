#include "transport/probe.h"

#include <algorithm>
#include <map>

#include "core/error.h"
#include "transport/internal/dds_adapter.h"

namespace budvln::transport {

ProbeResult ProbeDomain(const TransportConfig& config, std::chrono::milliseconds listen) {
  if (config.backend != "dds") {
    Fail("transport.backend: probe needs the dds backend, not '{}'", config.backend);
  }
  if (config.domain_id < 0 || config.domain_id > 232) {
    Fail("transport.domain_id: {} is outside the DDS range [0, 232]", config.domain_id);
  }
  internal::ParticipantOptions o;
  o.domain_id = config.domain_id;
  o.profile = ParticipantProfileName(config.profile);
  o.name = "budvln-probe";
  o.interfaces = config.interfaces;
  o.profiles_file = config.profiles_file;
  o.discovery_servers = config.discovery_servers;
  o.initial_peers = config.initial_peers;
  o.security = config.security;
  const internal::ProbeReport report = internal::Probe(o, listen);

  ProbeResult r;
  for (const auto& p : report.participants) r.participants.push_back({p.guid, p.name});
  std::sort(r.participants.begin(), r.participants.end(), [](const auto& a, const auto& b) {
    return a.name < b.name || (a.name == b.name && a.guid < b.guid);
  });
  std::map<std::string, ProbeTopic> topics;
  for (const auto& e : report.endpoints) {
    ProbeTopic& t = topics[e.topic];
    t.name = e.topic;
    t.type = e.type;
    (e.writer ? t.writers : t.readers) += 1;
  }
  for (auto& [name, t] : topics) r.topics.push_back(std::move(t));
  return r;
}

std::string FormatProbe(const ProbeResult& r, int domain_id) {
  std::string s = fmt::format("domain {}: {} participant(s)\n", domain_id, r.participants.size());
  for (const auto& p : r.participants)
    s += fmt::format("  participant {:<24} {}\n", p.name, p.guid);
  s += fmt::format("{} topic(s)\n", r.topics.size());
  for (const auto& t : r.topics) {
    s += fmt::format("  topic {:<24} type {:<26} writers {} readers {}\n", t.name, t.type,
                     t.writers, t.readers);
  }
  return s;
}

}  // namespace budvln::transport
