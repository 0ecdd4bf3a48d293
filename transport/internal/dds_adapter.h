// The only seam to Fast DDS: every Fast DDS type, header and call of
// transport/ is in dds_adapter.cc, so a move to Fast DDS 3.x (renamed
// namespaces, headers, return types and env var) changes that one file.
// Internal to transport/; nothing here exposes a Fast DDS type.
//
// Profiles: the first participant of a process loads the QoS profiles once:
// the file of transport.profiles_file when set, else the file of
// FASTRTPS_DEFAULT_PROFILES_FILE when set (Fast DDS loads it itself), else
// the built-in copy of configs/dds/budvln.xml compiled into the binary. The
// chosen source replaces the built-in profiles entirely.
//
// Thread safety: participants, writers and readers may be used from any
// thread; one thread at a time per writer's Write and per reader's TakeNext.
// The on_data callback of a reader runs on a Fast DDS thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "transport/security.h"
#include "transport/topics.h"

namespace budvln::transport::internal {

struct ParticipantOptions {
  int domain_id = 0;
  std::string profile = "budvln_participant";  // XML participant profile
  std::string name = "budvln";                 // participant name shown by probe
  std::vector<std::string> interfaces;         // IPv4 addresses for UDP; empty: profile's choice
  std::string profiles_file;                   // empty: FASTRTPS_DEFAULT_PROFILES_FILE or built-in
  std::vector<std::string> discovery_servers;  // "IP:port"; non-empty: discovery-server client
  std::vector<std::string> initial_peers;      // "IP" or "IP:port" unicast discovery peers
  bool shared_memory = true;                   // false: no data-sharing, no SHM transport
  std::optional<SecurityFiles> security;       // DDS Security plugins on (transport/security.h)
};

// One DDS chunk of a message (the IDL's BigChunk / SmallChunk minus payload).
struct ChunkHeader {
  uint64_t stream_id = 0;
  uint64_t message_id = 0;
  uint32_t index = 0;
  uint32_t count = 0;
  uint64_t message_size = 0;
};

class DdsParticipant;  // a DomainParticipant with its publisher and subscriber

// Throws Error naming the profile, domain or interface on failure.
std::shared_ptr<DdsParticipant> CreateParticipant(const ParticipantOptions& options);

class DdsChunkWriter {
 public:
  enum class Result { kOk, kTimeout };
  virtual ~DdsChunkWriter() = default;
  // Writes one chunk (payload.size() <= ChunkCapacity()). Blocks at most the
  // profile's max_blocking_time while a keep-all history is full: kTimeout.
  virtual Result Write(const ChunkHeader& header, std::span<const uint8_t> payload) = 0;
  virtual int Matched() const = 0;
  virtual size_t ChunkCapacity() const = 0;
  // True once every matched reader acknowledged every chunk written so far.
  virtual bool WaitAcknowledged(std::chrono::nanoseconds timeout) = 0;
};

class DdsChunkReader {
 public:
  virtual ~DdsChunkReader() = default;
  // Takes the next chunk, if any, without blocking; the payload is moved into
  // *payload. Returns false when the history holds no valid sample.
  virtual bool TakeNext(ChunkHeader* header, std::vector<uint8_t>* payload) = 0;
  virtual int Matched() const = 0;
};

// A DDS topic of chunks: its name, its chunk type, the XML profile base
// name of its endpoints (<profile>_writer / <profile>_reader) and the
// partition an endpoint is made in (link.h).
struct ChunkTopic {
  std::string name;
  bool big_chunks = false;  // BigChunk (1 MiB) or SmallChunk (16 KiB)
  std::string profile;
  std::string partition;
};
ChunkTopic DataTopic(const TopicSpec& spec, const std::string& partition);
// The credit topic of a keep-all topic (flow_control.h), in the partition of
// its data endpoints.
ChunkTopic FlowTopic(const TopicSpec& spec, const std::string& partition);

// Throw Error when the topic's profiles are missing or the entity cannot be
// created. on_data is called (on a Fast DDS thread) whenever samples arrive.
std::unique_ptr<DdsChunkWriter> CreateChunkWriter(std::shared_ptr<DdsParticipant> participant,
                                                  const ChunkTopic& topic);
std::unique_ptr<DdsChunkReader> CreateChunkReader(std::shared_ptr<DdsParticipant> participant,
                                                  const ChunkTopic& topic,
                                                  std::function<void()> on_data);

// The QoS the loaded profiles give an endpoint of a topic (for checking the
// profiles against topics.h). Loads the profiles like CreateParticipant.
struct EndpointQos {
  bool reliable = false;
  bool keep_all = false;
  bool transient_local = false;
  int depth = 0;              // keep-last depth
  int max_samples = 0;        // resource limit
  bool data_sharing = false;  // AUTOMATIC or ON
};
EndpointQos ProfileQos(const TopicSpec& spec, bool writer, const std::string& profiles_file);

// What a probe participant saw on a domain.
struct DiscoveredEndpoint {
  std::string topic, type, participant_guid;
  std::vector<std::string> partitions;
  bool writer = false;
};
struct DiscoveredParticipant {
  std::string guid, name;
};
struct ProbeReport {
  std::vector<DiscoveredParticipant> participants;
  std::vector<DiscoveredEndpoint> endpoints;
};
// Joins the domain as a silent participant for `listen`, then reports.
ProbeReport Probe(const ParticipantOptions& options, std::chrono::milliseconds listen);

}  // namespace budvln::transport::internal
