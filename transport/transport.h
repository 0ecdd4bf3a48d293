// How the learner and the actors reach each other: a Transport per process
// (or per in-process participant), made from the `transport.*` config keys.
//
//   auto t = transport::Transport::Create(transport::TransportConfigSection().Read(config),
//                                         "learner");
//   auto tasks = t->MakeWriter<Task>();        // learner -> actors
//   auto rollouts = t->MakeReader<Rollout>();  // actors -> learner
//   rollouts->Take(&rollout, std::chrono::milliseconds(100));
//
// backend "dds": one Fast DDS participant on transport.domain_id, QoS from
// the XML profiles (configs/dds/budvln.xml, built in; transport.profiles_file
// or FASTRTPS_DEFAULT_PROFILES_FILE to override), UDP restricted to
// transport.interfaces when given. backend "memory": the in-process twin
// (memory_link.h); Transports of one process on the same domain id meet.
//
// Topics and their semantics: topics.h. Endpoints: endpoints.h.
//
// Ownership and shutdown: endpoints share ownership of what they use, so a
// Transport may be destroyed before or after its endpoints. Shutdown order
// for a component: Flush() writers whose last messages matter (a writer
// destroyed with messages in flight loses them), Close() every endpoint
// (unblocks its threads), join the threads, destroy the endpoints, destroy
// the Transport.
//
// Thread safety: MakeWriter / MakeReader may be called from any thread.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/config.h"
#include "transport/endpoints.h"
#include "transport/link.h"
#include "transport/security.h"
#include "transport/topics.h"

namespace budvln::transport {

struct TransportConfig {
  std::string backend = "dds";  // "dds" or "memory"
  int domain_id = 0;            // experiments on different domain ids never meet
  // Participant profile: "default" (UDPv4 + SHM, multicast discovery) or
  // "loopback" (127.0.0.1 only, unicast discovery; for tests and one host).
  std::string profile = "default";
  std::string profiles_file;            // DDS XML profiles replacing the built-in ones
  std::vector<std::string> interfaces;  // IPv4 addresses UDP may use; empty: all
  // Discovery without multicast. Servers: "IP:port" of `fastdds discovery -i K
  // -l IP -p port`, K being the entry's position; participants become their
  // clients. Initial peers: "IP" (every participant slot on the domain) or
  // "IP:port" (one metatraffic unicast port) to discover by unicast.
  std::vector<std::string> discovery_servers;
  std::vector<std::string> initial_peers;
  // Shared memory between processes of one host (Fast DDS data-sharing and
  // its SHM transport). Off: UDP only, slower on one host, but a process
  // killed with SIGKILL can no longer leave a mutex locked that another
  // process then times out on (docs/distributed.md, "Faults").
  bool shared_memory = true;
  // Not a config key: the participant's DDS Security identity, from the
  // `security` section (SecurityFor(config, role), transport/security.h).
  std::optional<SecurityFiles> security;
};

const config::Section<TransportConfig>& TransportConfigSection();

// The `transport` section plus, for the dds backend, the DDS Security
// identity of a participant of `role` ("learner" or "actor"; the `security`
// section). Throws Error naming a bad key or a missing security file.
TransportConfig TransportConfigFor(const config::Config& config, std::string_view role);

class Transport {
 public:
  // Throws Error on a bad backend, profile, profiles file or domain id.
  // `participant_name` is what `budvln transport probe` shows.
  static std::unique_ptr<Transport> Create(const TransportConfig& config,
                                           std::string_view participant_name = "budvln");
  explicit Transport(std::unique_ptr<Link> link) : link_(std::move(link)) {}

  template <typename R>
  std::unique_ptr<Writer<R>> MakeWriter() {
    return std::make_unique<Writer<R>>(link_->OpenWriter(TopicOf<R>::kTopic));
  }
  template <typename R>
  std::unique_ptr<Reader<R>> MakeReader() {
    return std::make_unique<Reader<R>>(link_->OpenReader(TopicOf<R>::kTopic));
  }
  Link& link() { return *link_; }

 private:
  std::unique_ptr<Link> link_;
};

// The XML participant profile of a TransportConfig::profile value.
std::string ParticipantProfileName(const std::string& profile);

}  // namespace budvln::transport
