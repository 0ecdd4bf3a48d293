#include "transport/probe.h"

#include <algorithm>
#include <map>
#include <set>

#include "core/error.h"
#include "core/log.h"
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
  // Participant GUID prefix (an endpoint's GUID up to its entity id) -> name.
  std::map<std::string, std::string> names;
  for (const auto& p : report.participants) names[p.guid.substr(0, p.guid.rfind('|'))] = p.name;
  const auto name_of = [&](const std::string& guid) {
    const auto it = names.find(guid);
    return it != names.end() && !it->second.empty() ? it->second : guid;
  };
  std::map<std::string, ProbeTopic> topics;
  std::map<RunId, std::pair<std::set<std::string>, std::set<std::string>>> runs;
  std::set<std::string> unbound;
  for (const auto& e : report.endpoints) {
    ProbeTopic& t = topics[e.topic];
    t.name = e.topic;
    t.type = e.type;
    (e.writer ? t.writers : t.readers) += 1;
    for (const std::string& partition : e.partitions) {
      if (partition == kAnyRunPartition && !e.writer && e.topic == TopicName(Topic::kControl)) {
        unbound.insert(name_of(e.participant_guid));
      }
      const auto run = RunOfPartition(partition);
      if (!run || !e.writer) continue;
      if (e.topic == TopicName(Topic::kTasks)) runs[*run].first.insert(name_of(e.participant_guid));
      if (e.topic == TopicName(Topic::kStatus)) {
        runs[*run].second.insert(name_of(e.participant_guid));
      }
    }
  }
  for (auto& [name, t] : topics) r.topics.push_back(std::move(t));
  for (auto& [id, who] : runs) {
    r.runs.push_back(
        {id, {who.first.begin(), who.first.end()}, {who.second.begin(), who.second.end()}});
  }
  r.unbound.assign(unbound.begin(), unbound.end());
  return r;
}

std::string FormatProbe(const ProbeResult& r, int domain_id) {
  std::string s = fmt::format("domain {}: {} participant(s)\n", domain_id, r.participants.size());
  for (const auto& p : r.participants)
    s += fmt::format("  participant {:<24} {}\n", p.name, p.guid);
  s += fmt::format("{} run(s)\n", r.runs.size());
  for (const auto& run : r.runs) {
    s += fmt::format(
        "  run {}: learner {}; {} actor(s){}{}\n", run.id.Hex(),
        run.learners.empty() ? "(none heard)" : fmt::format("{}", fmt::join(run.learners, ", ")),
        run.actors.size(), run.actors.empty() ? "" : ": ",
        fmt::format("{}", fmt::join(run.actors, ", ")));
  }
  if (!r.unbound.empty()) {
    s += fmt::format("{} actor(s) not yet bound to a run: {}\n", r.unbound.size(),
                     fmt::join(r.unbound, ", "));
  }
  s += fmt::format("{} topic(s)\n", r.topics.size());
  for (const auto& t : r.topics) {
    s += fmt::format("  topic {:<24} type {:<26} writers {} readers {}\n", t.name, t.type,
                     t.writers, t.readers);
  }
  return s;
}

}  // namespace budvln::transport
