#include "transport/transport.h"

#include <algorithm>
#include <mutex>

#include "core/error.h"
#include "core/log.h"
#include "transport/dds_link.h"
#include "transport/memory_link.h"
#include "transport/shm_reaper.h"

namespace budvln::transport {

const config::Section<TransportConfig>& TransportConfigSection() {
  static const auto* section =
      &(new config::Section<TransportConfig>("transport"))
           ->Key("backend", &TransportConfig::backend,
                 "How processes meet: dds (Fast DDS) or memory (one process only)",
                 {.choices = {"dds", "memory"}})
           .Key("domain_id", &TransportConfig::domain_id,
                "DDS domain id (runs sharing one are kept apart by their run partitions)", {0, 232})
           .Key("profile", &TransportConfig::profile,
                "DDS participant profile: default (UDP + SHM, multicast discovery) or loopback "
                "(127.0.0.1 only)",
                {.choices = {"default", "loopback"}})
           .Key("profiles_file", &TransportConfig::profiles_file,
                "DDS XML profiles replacing the built-in configs/dds/budvln.xml (empty: built-in "
                "or FASTRTPS_DEFAULT_PROFILES_FILE)")
           .Key("interfaces", &TransportConfig::interfaces,
                "IPv4 addresses DDS may use for UDP (empty: the profile's choice)")
           .Key("discovery_servers", &TransportConfig::discovery_servers,
                "IP:port of Fast DDS discovery servers (`fastdds discovery -i K`, K = position in "
                "this list); empty: the profile's discovery (multicast by default)")
           .Key("initial_peers", &TransportConfig::initial_peers,
                "Hosts to discover by unicast: IP (all participant slots) or IP:port")
           .Key("shared_memory", &TransportConfig::shared_memory,
                "Use shared memory between processes of one host (DDS data-sharing, SHM); false: "
                "UDP only, immune to processes killed with SIGKILL holding its locks")
           .Key("clean_dead_shm", &TransportConfig::clean_dead_shm,
                "Remove the Fast DDS shared-memory files (/dev/shm) of processes that ended "
                "without closing them (killed), when a transport opens and closes");
  return *section;
}

std::string RunPartition(const RunId& run) {
  BUDVLN_CHECK(run.valid());
  return std::string(kRunPartitionPrefix) + run.Hex();
}

std::optional<RunId> RunOfPartition(std::string_view partition) {
  if (!partition.starts_with(kRunPartitionPrefix)) return std::nullopt;
  return RunId::Parse(partition.substr(kRunPartitionPrefix.size()));
}

std::string ParticipantProfileName(const std::string& profile) {
  if (profile == "default") return "budvln_participant";
  if (profile == "loopback") return "budvln_participant_loopback";
  Fail("transport.profile: unknown profile '{}' (expected default or loopback)", profile);
}

TransportConfig TransportConfigFor(const config::Config& config, std::string_view role) {
  TransportConfig t = TransportConfigSection().Read(config);
  if (t.backend == "dds") t.security = SecurityFor(config, role);
  return t;
}

namespace {
// Once per process: a domain that any host of the network may join.
void WarnOpenDomain(const TransportConfig& config) {
  static std::once_flag once;
  std::call_once(once, [&] {
    const bool loopback_only =
        !config.interfaces.empty() &&
        std::all_of(config.interfaces.begin(), config.interfaces.end(),
                    [](const std::string& a) { return a.rfind("127.", 0) == 0; });
    if (loopback_only) return;
    spdlog::warn(
        "transport: DDS domain {} is open: any host on the network can read the weights and "
        "publish rollouts (no `security:` section; docs/security.md)",
        config.domain_id);
  });
}
}  // namespace

namespace {

void ReportReaped(const ShmReaped& r, const char* whose) {
  if (r.files == 0) return;
  spdlog::info("transport: removed {} Fast DDS shared-memory files ({:.1f} MiB) {}", r.files,
               static_cast<double>(r.bytes) / (1 << 20), whose);
}

}  // namespace

std::unique_ptr<Transport> Transport::Create(const TransportConfig& config,
                                             std::string_view participant_name) {
  if (config.backend == "memory") {
    return std::make_unique<Transport>(MakeMemoryLink(config.domain_id));
  }
  if (config.backend != "dds") {
    Fail("transport.backend: unknown backend '{}' (expected dds or memory)", config.backend);
  }
  DdsOptions o;
  o.domain_id = config.domain_id;
  o.profile = ParticipantProfileName(config.profile);
  o.participant_name = std::string(participant_name);
  o.interfaces = config.interfaces;
  o.profiles_file = config.profiles_file;
  o.discovery_servers = config.discovery_servers;
  o.initial_peers = config.initial_peers;
  o.shared_memory = config.shared_memory;
  o.security = config.security;
  if (!config.security && config.profile != "loopback") WarnOpenDomain(config);
  if (config.clean_dead_shm) ReportReaped(RemoveDeadFastDdsShm(), "left by ended processes");
  return std::make_unique<Transport>(MakeDdsLink(o), config.clean_dead_shm);
}

Transport::~Transport() {
  link_.reset();  // this process's own files go with its participant
  // What processes killed while this one ran left behind (a short grace:
  // files changed in the last seconds may be a starting process's).
  if (clean_dead_shm_) {
    ReportReaped(RemoveDeadFastDdsShm("/dev/shm", std::chrono::seconds(3)),
                 "left by processes that ended during the run");
  }
}

}  // namespace budvln::transport
