// Fast DDS 2.9 behind transport's own types (see dds_adapter.h). A port to
// Fast DDS 3.x changes this file only: headers move to fastdds/..., the
// fastrtps namespaces become fastdds, ReturnCode_t becomes an int alias,
// FASTRTPS_DEFAULT_PROFILES_FILE becomes FASTDDS_DEFAULT_PROFILES_FILE, and
// fastddsgen 3 generates different type-support names.
#include "transport/internal/dds_adapter.h"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "budvln_wirePubSubTypes.h"
#include "core/error.h"

namespace budvln::transport::internal {

extern const char kBuiltinProfiles[];  // builtin_profiles.cc, generated from configs/dds/budvln.xml

namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
constexpr const char* kProfilesEnv = "FASTRTPS_DEFAULT_PROFILES_FILE";

// Loads the profiles once per process; returns where they came from.
const std::string& LoadProfiles(const std::string& file) {
  static std::mutex mu;
  static std::string source;  // guarded by mu; empty until loaded
  std::lock_guard<std::mutex> lock(mu);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (source.empty()) {
    // The process's only setenv (osmesa_renderer.cc) sets another variable, once.
    const char* env = std::getenv(kProfilesEnv);  // NOLINT(concurrency-mt-unsafe)
    if (!file.empty()) {
      if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
        Fail("transport.profiles_file: cannot load DDS profiles from '{}'", file);
      }
      source = file;
    } else if (env != nullptr && *env != '\0') {
      if (factory->load_profiles() != ReturnCode_t::RETCODE_OK) {
        Fail("{}: cannot load DDS profiles from '{}'", kProfilesEnv, env);
      }
      source = env;
    } else {
      const std::string xml = kBuiltinProfiles;
      if (factory->load_XML_profiles_string(xml.c_str(), xml.size()) != ReturnCode_t::RETCODE_OK) {
        Fail("transport: the built-in DDS profiles do not load");
      }
      source = "built-in configs/dds/budvln.xml";
    }
  } else if (!file.empty() && file != source) {
    Fail(
        "transport.profiles_file: '{}' requested, but this process already loaded DDS "
        "profiles from {}",
        file, source);
  }
  return source;
}

std::string GuidString(const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::ostringstream s;
  s << guid;
  return s.str();
}

// Adds "IP" (the metatraffic unicast ports of participant slots 0-7 on the
// domain, RTPS default port mapping) or "IP:port" to the initial peers.
void AddInitialPeer(const std::string& peer, int domain_id, dds::DomainParticipantQos* qos) {
  using eprosima::fastrtps::rtps::IPLocator;
  using eprosima::fastrtps::rtps::Locator_t;
  const size_t colon = peer.find(':');
  const std::string ip = peer.substr(0, colon);
  std::vector<uint32_t> ports;
  if (colon != std::string::npos) {
    char* end = nullptr;
    const uint64_t port = std::strtoull(peer.c_str() + colon + 1, &end, 10);
    if (*end != '\0' || port == 0 || port > 65535) {
      Fail("transport.initial_peers: bad port in '{}' (expected IP or IP:port)", peer);
    }
    ports.push_back(static_cast<uint32_t>(port));
  } else {
    // Port base 7400, domain gain 250, unicast offset 10, participant gain 2.
    for (uint32_t slot = 0; slot < 8; ++slot) {
      ports.push_back(7400 + 250 * static_cast<uint32_t>(domain_id) + 10 + 2 * slot);
    }
  }
  for (uint32_t port : ports) {
    Locator_t locator;
    if (!IPLocator::setIPv4(locator, ip)) {
      Fail("transport.initial_peers: '{}' is not an IPv4 address", ip);
    }
    locator.port = port;
    qos->wire_protocol().builtin.initialPeersList.push_back(locator);
  }
}

// The DDS Security plugins (PKI-DH authentication, permissions access
// control, AES-GCM-GMAC crypto) with one identity's files.
void AddSecurity(const SecurityFiles& f, dds::DomainParticipantQos* qos) {
  auto& props = qos->properties().properties();
  auto set = [&](const std::string& name, const std::string& value) {
    props.emplace_back(name, value);
  };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set(auth + "identity_ca", "file://" + f.ca);
  set(auth + "identity_certificate", "file://" + f.certificate);
  set(auth + "private_key", "file://" + f.private_key);
  set(auth + "identity_crl", "file://" + f.crl);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set(access + "permissions_ca", "file://" + f.ca);
  set(access + "governance", "file://" + f.governance);
  set(access + "permissions", "file://" + f.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

dds::DomainParticipant* NewParticipant(const ParticipantOptions& o,
                                       dds::DomainParticipantListener* listener) {
  const std::string& source = LoadProfiles(o.profiles_file);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(o.profile, qos) != ReturnCode_t::RETCODE_OK) {
    Fail("transport.profile: no DDS participant profile '{}' in {}", o.profile, source);
  }
  qos.name(o.name);
  if (o.security) AddSecurity(*o.security, &qos);
  if (!o.interfaces.empty()) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    for (const std::string& a : o.interfaces) udp->interfaceWhiteList.push_back(a);
    qos.transport().user_transports.clear();
    qos.transport().user_transports.push_back(udp);
    qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    qos.transport().use_builtin_transports = false;
  }
  if (!o.shared_memory && qos.transport().use_builtin_transports) {
    // The builtin transports are UDPv4 and SHM: keep UDPv4 only.
    qos.transport().user_transports.clear();
    qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    qos.transport().use_builtin_transports = false;
  } else if (!o.shared_memory) {
    // Explicit transports (the profile's or the interfaces'): drop any SHM one.
    auto& t = qos.transport().user_transports;
    t.erase(std::remove_if(t.begin(), t.end(),
                           [](const auto& d) {
                             return std::dynamic_pointer_cast<
                                        eprosima::fastdds::rtps::SharedMemTransportDescriptor>(d) !=
                                    nullptr;
                           }),
            t.end());
  }
  if (!o.discovery_servers.empty()) {
    auto& discovery = qos.wire_protocol().builtin.discovery_config;
    discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    discovery.m_DiscoveryServers.clear();
    // The ROS_DISCOVERY_SERVER syntax: position K is server id K.
    const std::string list = fmt::format("{}", fmt::join(o.discovery_servers, ";"));
    if (!eprosima::fastdds::rtps::load_environment_server_info(list,
                                                               discovery.m_DiscoveryServers)) {
      Fail("transport.discovery_servers: cannot use '{}' (expected IP:port entries)", list);
    }
  }
  for (const std::string& peer : o.initial_peers) AddInitialPeer(peer, o.domain_id, &qos);
  dds::DomainParticipant* p =
      factory->create_participant(o.domain_id, qos, listener, dds::StatusMask::all());
  if (p == nullptr) {
    Fail(
        "transport: cannot create a DDS participant on domain {} with profile '{}' (interfaces: "
        "{}){}",
        o.domain_id, o.profile,
        o.interfaces.empty() ? "profile's" : fmt::to_string(o.interfaces.size()),
        o.security ? fmt::format("; security identity {} rejected (a certificate not signed by "
                                 "its CA, a wrong key, or unsigned governance/permissions?)",
                                 o.security->certificate)
                   : "");
  }
  return p;
}

template <typename Sample>
const char* TypeName();
template <>
const char* TypeName<wire::BigChunk>() {
  return "budvln::wire::BigChunk";
}
template <>
const char* TypeName<wire::SmallChunk>() {
  return "budvln::wire::SmallChunk";
}

}  // namespace

class DdsParticipant {
 public:
  explicit DdsParticipant(const ParticipantOptions& o)
      : p_(NewParticipant(o, nullptr)),
        secured_(o.security.has_value()),
        shared_memory_(o.shared_memory) {
    dds::TypeSupport big(new wire::BigChunkPubSubType());
    dds::TypeSupport small(new wire::SmallChunkPubSubType());
    big.register_type(p_, TypeName<wire::BigChunk>());
    small.register_type(p_, TypeName<wire::SmallChunk>());
  }
  ~DdsParticipant() {
    p_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(p_);
  }

  dds::Topic* TopicFor(const ChunkTopic& topic) {
    std::lock_guard<std::mutex> lock(mu_);
    dds::Topic*& t = topics_[topic.name];
    if (t == nullptr) {
      t = p_->create_topic(
          topic.name, topic.big_chunks ? TypeName<wire::BigChunk>() : TypeName<wire::SmallChunk>(),
          dds::TOPIC_QOS_DEFAULT);
      if (t == nullptr) Fail("transport: cannot create DDS topic '{}'{}", topic.name, DenialHint());
    }
    return t;
  }
  // The publisher (subscriber) of one partition: DDS sets partitions on
  // publishers and subscribers, so each partition gets one of each, made on
  // first use and kept until the participant goes.
  dds::Publisher* PublisherFor(const std::string& partition) {
    return InPartition(&publishers_, partition, dds::PUBLISHER_QOS_DEFAULT, "publisher",
                       [&](const auto& qos) { return p_->create_publisher(qos); });
  }
  dds::Subscriber* SubscriberFor(const std::string& partition) {
    return InPartition(&subscribers_, partition, dds::SUBSCRIBER_QOS_DEFAULT, "subscriber",
                       [&](const auto& qos) { return p_->create_subscriber(qos); });
  }
  // Why an entity could not be created, when security may be the reason.
  const char* DenialHint() const {
    return secured_ ? " (security: not granted to this identity by the run's permissions?)" : "";
  }
  bool shared_memory() const { return shared_memory_; }

 private:
  // The entity of `cache` for `partition`, made with `defaults` plus the
  // partition by `create` when there is none yet.
  template <typename Entity, typename Qos, typename Create>
  Entity* InPartition(std::map<std::string, Entity*>* cache, const std::string& partition, Qos qos,
                      const char* what, Create create) {
    std::lock_guard<std::mutex> lock(mu_);
    Entity*& entity = (*cache)[partition];
    if (entity == nullptr) {
      qos.partition().push_back(partition.c_str());
      entity = create(qos);
      if (entity == nullptr) {
        Fail("transport: cannot create a DDS {} in partition '{}'{}", what, partition,
             DenialHint());
      }
    }
    return entity;
  }

  dds::DomainParticipant* p_;
  bool secured_;
  bool shared_memory_;
  std::mutex mu_;
  std::map<std::string, dds::Topic*> topics_;            // guarded by mu_
  std::map<std::string, dds::Publisher*> publishers_;    // by partition; guarded by mu_
  std::map<std::string, dds::Subscriber*> subscribers_;  // by partition; guarded by mu_
};

std::shared_ptr<DdsParticipant> CreateParticipant(const ParticipantOptions& options) {
  return std::make_shared<DdsParticipant>(options);
}

namespace {

std::string ProfileName(const std::string& profile, bool writer) {
  return profile + (writer ? "_writer" : "_reader");
}

template <typename Sample>
class ChunkWriter final : public DdsChunkWriter {
 public:
  ChunkWriter(std::shared_ptr<DdsParticipant> p, const ChunkTopic& topic)
      : p_(std::move(p)), pub_(p_->PublisherFor(topic.partition)) {
    dds::DataWriterQos qos;
    const std::string profile = ProfileName(topic.profile, true);
    if (pub_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      Fail("transport: no DDS data_writer profile '{}' in the loaded profiles", profile);
    }
    if (!p_->shared_memory()) qos.data_sharing().off();
    w_ = pub_->create_datawriter(p_->TopicFor(topic), qos);
    if (w_ == nullptr) {
      Fail("transport: cannot create the DDS writer of '{}'{}", topic.name, p_->DenialHint());
    }
  }
  ~ChunkWriter() override { pub_->delete_datawriter(w_); }

  Result Write(const ChunkHeader& h, std::span<const uint8_t> payload) override {
    sample_.stream_id(h.stream_id);
    sample_.message_id(h.message_id);
    sample_.chunk_index(h.index);
    sample_.chunk_count(h.count);
    sample_.message_size(h.message_size);
    sample_.payload().assign(payload.begin(), payload.end());
    return w_->write(&sample_, dds::HANDLE_NIL) == ReturnCode_t::RETCODE_OK ? Result::kOk
                                                                            : Result::kTimeout;
  }
  int Matched() const override {
    dds::PublicationMatchedStatus s;
    w_->get_publication_matched_status(s);
    return s.current_count;
  }
  bool WaitAcknowledged(std::chrono::nanoseconds timeout) override {
    const auto ns = std::max<int64_t>(0, timeout.count());
    const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ns / 1000000000),
                                           static_cast<uint32_t>(ns % 1000000000));
    return w_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
  }
  size_t ChunkCapacity() const override {
    return std::is_same_v<Sample, wire::BigChunk> ? 1048576 : 16384;
  }

 private:
  std::shared_ptr<DdsParticipant> p_;
  dds::Publisher* pub_;  // owned by *p_
  dds::DataWriter* w_ = nullptr;
  Sample sample_;
};

class CallbackListener final : public dds::DataReaderListener {
 public:
  explicit CallbackListener(std::function<void()> cb) : cb_(std::move(cb)) {}
  void on_data_available(dds::DataReader*) override { cb_(); }

 private:
  std::function<void()> cb_;
};

template <typename Sample>
class ChunkReader final : public DdsChunkReader {
 public:
  ChunkReader(std::shared_ptr<DdsParticipant> p, const ChunkTopic& topic,
              std::function<void()> on_data)
      : p_(std::move(p)), sub_(p_->SubscriberFor(topic.partition)), listener_(std::move(on_data)) {
    dds::DataReaderQos qos;
    const std::string profile = ProfileName(topic.profile, false);
    if (sub_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      Fail("transport: no DDS data_reader profile '{}' in the loaded profiles", profile);
    }
    if (!p_->shared_memory()) qos.data_sharing().off();
    r_ = sub_->create_datareader(p_->TopicFor(topic), qos, &listener_,
                                 dds::StatusMask::data_available());
    if (r_ == nullptr) {
      Fail("transport: cannot create the DDS reader of '{}'{}", topic.name, p_->DenialHint());
    }
  }
  ~ChunkReader() override {
    r_->set_listener(nullptr);
    sub_->delete_datareader(r_);
  }

  bool TakeNext(ChunkHeader* h, std::vector<uint8_t>* payload) override {
    dds::SampleInfo info;
    while (r_->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      h->stream_id = sample_.stream_id();
      h->message_id = sample_.message_id();
      h->index = sample_.chunk_index();
      h->count = sample_.chunk_count();
      h->message_size = sample_.message_size();
      payload->swap(sample_.payload());
      return true;
    }
    return false;
  }
  int Matched() const override {
    dds::SubscriptionMatchedStatus s;
    r_->get_subscription_matched_status(s);
    return s.current_count;
  }

 private:
  std::shared_ptr<DdsParticipant> p_;
  dds::Subscriber* sub_;  // owned by *p_
  CallbackListener listener_;
  dds::DataReader* r_ = nullptr;
  Sample sample_;
};

}  // namespace

ChunkTopic DataTopic(const TopicSpec& spec, const std::string& partition) {
  return {std::string(spec.name), spec.big_chunks, std::string(spec.profile), partition};
}

ChunkTopic FlowTopic(const TopicSpec& spec, const std::string& partition) {
  return {std::string(spec.name) + "/flow", false, "budvln_flow", partition};
}

std::unique_ptr<DdsChunkWriter> CreateChunkWriter(std::shared_ptr<DdsParticipant> participant,
                                                  const ChunkTopic& topic) {
  if (topic.big_chunks) {
    return std::make_unique<ChunkWriter<wire::BigChunk>>(std::move(participant), topic);
  }
  return std::make_unique<ChunkWriter<wire::SmallChunk>>(std::move(participant), topic);
}

std::unique_ptr<DdsChunkReader> CreateChunkReader(std::shared_ptr<DdsParticipant> participant,
                                                  const ChunkTopic& topic,
                                                  std::function<void()> on_data) {
  if (topic.big_chunks) {
    return std::make_unique<ChunkReader<wire::BigChunk>>(std::move(participant), topic,
                                                         std::move(on_data));
  }
  return std::make_unique<ChunkReader<wire::SmallChunk>>(std::move(participant), topic,
                                                         std::move(on_data));
}

EndpointQos ProfileQos(const TopicSpec& spec, bool writer, const std::string& profiles_file) {
  LoadProfiles(profiles_file);
  // Profiles are read through a publisher or subscriber; a disabled-by-default
  // participant factory entity is not needed: use the XML attributes directly.
  ParticipantOptions o;
  o.profile = "budvln_participant_loopback";
  o.profiles_file = profiles_file;
  o.domain_id = 231;  // no endpoints are created: nothing to cross-talk with
  DdsParticipant p(o);
  EndpointQos q;
  const auto fill = [&](const auto& qos) {
    q.reliable = qos.reliability().kind == dds::RELIABLE_RELIABILITY_QOS;
    q.keep_all = qos.history().kind == dds::KEEP_ALL_HISTORY_QOS;
    q.transient_local = qos.durability().kind == dds::TRANSIENT_LOCAL_DURABILITY_QOS;
    q.depth = qos.history().depth;
    q.max_samples = qos.resource_limits().max_samples;
    q.data_sharing = qos.data_sharing().kind() != dds::OFF;
  };
  const std::string profile = ProfileName(std::string(spec.profile), writer);
  if (writer) {
    dds::DataWriterQos qos;
    if (p.PublisherFor("profiles")->get_datawriter_qos_from_profile(profile, qos) !=
        ReturnCode_t::RETCODE_OK) {
      Fail("transport: no DDS data_writer profile '{}'", profile);
    }
    fill(qos);
  } else {
    dds::DataReaderQos qos;
    if (p.SubscriberFor("profiles")->get_datareader_qos_from_profile(profile, qos) !=
        ReturnCode_t::RETCODE_OK) {
      Fail("transport: no DDS data_reader profile '{}'", profile);
    }
    fill(qos);
  }
  return q;
}

namespace {

// Collects discovery callbacks of a probe participant.
class ProbeListener final : public dds::DomainParticipantListener {
 public:
  void on_participant_discovery(
      dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    std::lock_guard<std::mutex> lock(mu_);
    const std::string guid = GuidString(info.info.m_guid);
    if (info.status == Info::DISCOVERED_PARTICIPANT) {
      participants_[guid] = info.info.m_participantName.to_string();
    } else if (info.status != Info::CHANGED_QOS_PARTICIPANT) {
      participants_.erase(guid);
    }
  }
  void on_subscriber_discovery(dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    Record(GuidString(info.info.guid()), info.info.topicName().to_string(),
           info.info.typeName().to_string(), info.info.m_qos.m_partition.names(), false,
           info.status == Info::DISCOVERED_READER);
  }
  void on_publisher_discovery(dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    Record(GuidString(info.info.guid()), info.info.topicName().to_string(),
           info.info.typeName().to_string(), info.info.m_qos.m_partition.names(), true,
           info.status == Info::DISCOVERED_WRITER);
  }

  ProbeReport Report() {
    std::lock_guard<std::mutex> lock(mu_);
    ProbeReport r;
    for (const auto& [guid, name] : participants_) r.participants.push_back({guid, name});
    for (const auto& [guid, e] : endpoints_) r.endpoints.push_back(e);
    return r;
  }

 private:
  void Record(const std::string& guid, std::string topic, std::string type,
              std::vector<std::string> partitions, bool writer, bool discovered) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!discovered) {
      endpoints_.erase(guid);
      return;
    }
    // The participant part of an endpoint GUID is everything before the entity id.
    const std::string participant = guid.substr(0, guid.rfind('|'));
    endpoints_[guid] = {std::move(topic), std::move(type), participant, std::move(partitions),
                        writer};
  }

  std::mutex mu_;
  std::map<std::string, std::string> participants_;      // guarded by mu_
  std::map<std::string, DiscoveredEndpoint> endpoints_;  // guarded by mu_
};

}  // namespace

ProbeReport Probe(const ParticipantOptions& options, std::chrono::milliseconds listen) {
  ProbeListener listener;
  dds::DomainParticipant* p = NewParticipant(options, &listener);
  std::this_thread::sleep_for(listen);
  ProbeReport report = listener.Report();
  p->set_listener(nullptr);
  dds::DomainParticipantFactory::get_instance()->delete_participant(p);
  return report;
}

}  // namespace budvln::transport::internal
