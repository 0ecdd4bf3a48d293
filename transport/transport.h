// How the learner and the actors reach each other: a Transport per process
// (or per in-process participant), made from the `transport.*` config keys.
//
//   auto t = transport::Transport::Create(transport::TransportConfigSection().Read(config),
//                                         "learner");
//   auto tasks = t->MakeWriter<Task>(run.run_id());        // learner -> actors
//   auto rollouts = t->MakeReader<Rollout>(run.run_id());  // actors -> learner
//   rollouts->Take(&rollout, std::chrono::milliseconds(100));
//
// Runs are isolated: every endpoint belongs to one run (core/run_id.h) and
// is made in that run's partition (RunPartition), so runs sharing a domain,
// a host and a profile never match each other's endpoints, and on top of
// that readers drop messages stamped with another run's id (endpoints.h).
// A reader for no run (RunId{}) is made in the pattern partition that
// matches every run's (kAnyRunPartition): it hears every learner on the
// domain, which is how `budvln actor` finds the run it serves.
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
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/config.h"
#include "core/run_id.h"
#include "transport/endpoints.h"
#include "transport/link.h"
#include "transport/security.h"
#include "transport/topics.h"

namespace budvln::transport {

struct TransportConfig {
  std::string backend = "dds";  // "dds" or "memory"
  int domain_id = 0;            // participants of different domain ids never meet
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
  // Remove the Fast DDS shared-memory files that processes which ended
  // without closing them left in /dev/shm (transport/shm_reaper.h), when a
  // dds transport opens and when it closes.
  bool clean_dead_shm = true;
  // Not a config key: the participant's DDS Security identity, from the
  // `security` section (SecurityFor(config, role), transport/security.h).
  std::optional<SecurityFiles> security;
};

const config::Section<TransportConfig>& TransportConfigSection();

// The `transport` section plus, for the dds backend, the DDS Security
// identity of a participant of `role` ("learner" or "actor"; the `security`
// section). Throws Error naming a bad key or a missing security file.
TransportConfig TransportConfigFor(const config::Config& config, std::string_view role);

// The partition of a run's endpoints: "budvln-run-" and the id's 32 hex
// digits. kAnyRunPartition is the pattern that matches all of them.
inline constexpr std::string_view kRunPartitionPrefix = "budvln-run-";
inline constexpr std::string_view kAnyRunPartition = "budvln-run-*";
std::string RunPartition(const RunId& run);
// The run a partition name belongs to; nullopt for any other name.
std::optional<RunId> RunOfPartition(std::string_view partition);

class Transport {
 public:
  // Throws Error on a bad backend, profile, profiles file or domain id.
  // `participant_name` is what `budvln transport probe` shows.
  static std::unique_ptr<Transport> Create(const TransportConfig& config,
                                           std::string_view participant_name = "budvln");
  explicit Transport(std::unique_ptr<Link> link, bool clean_dead_shm = false)
      : link_(std::move(link)), clean_dead_shm_(clean_dead_shm) {}
  ~Transport();
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  // An endpoint of run `run` (which must be valid) in its partition.
  template <typename R>
  std::unique_ptr<Writer<R>> MakeWriter(const RunId& run) {
    return std::make_unique<Writer<R>>(link_->OpenWriter(TopicOf<R>::kTopic, RunPartition(run)),
                                       run);
  }
  // A reader of run `run`, or of every run when `run` is invalid.
  template <typename R>
  std::unique_ptr<Reader<R>> MakeReader(const RunId& run) {
    return std::make_unique<Reader<R>>(
        link_->OpenReader(TopicOf<R>::kTopic,
                          run.valid() ? RunPartition(run) : std::string(kAnyRunPartition)),
        run);
  }
  Link& link() { return *link_; }

 private:
  std::unique_ptr<Link> link_;
  bool clean_dead_shm_ = false;
};

// The XML participant profile of a TransportConfig::profile value.
std::string ParticipantProfileName(const std::string& profile);

}  // namespace budvln::transport
