// The Fast DDS implementation of link.h: one DomainParticipant per Link.
//
//   ByteWriter::Write(message)            ByteReader::Take()
//     split into chunks (1 MiB / 16 KiB)    on_data (Fast DDS thread) -> notify
//     DataWriter::write each chunk;         take chunks, reassemble per writer
//     TIMEOUT (keep-all history full):      stream; a message whose chunks do
//     retry until the deadline              not all arrive is discarded and
//                                           counted in incomplete()
//
// Chunks of one message follow each other on a reliable topic; on keep-last
// and best-effort topics some may be lost, which the reassembly detects from
// the chunk index. A writer that gives up on a message at its deadline
// (WriteResult::kTimeout) leaves a prefix that readers discard.
//
// Thread safety, ownership and shutdown: as link.h.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "transport/link.h"
#include "transport/security.h"

namespace budvln::transport {

struct DdsOptions {
  int domain_id = 0;
  std::string profile = "budvln_participant";  // XML participant profile
  std::string participant_name = "budvln";
  std::vector<std::string> interfaces;         // IPv4 addresses for UDP; empty: the profile's
  std::string profiles_file;                   // empty: FASTRTPS_DEFAULT_PROFILES_FILE or built-in
  std::vector<std::string> discovery_servers;  // TransportConfig::discovery_servers
  std::vector<std::string> initial_peers;      // TransportConfig::initial_peers
  bool shared_memory = true;                   // TransportConfig::shared_memory
  std::optional<SecurityFiles> security;       // TransportConfig::security
};

// Creates the participant. Throws Error (unknown profile, bad interface,
// domain id out of range).
std::unique_ptr<Link> MakeDdsLink(const DdsOptions& options);

}  // namespace budvln::transport
