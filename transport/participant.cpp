#include "transport/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "core/base/install_layout.hpp"

namespace doblab::transport {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

std::string default_profile_path() {
  if (const char* env = std::getenv("DOBLAB_DDS_PROFILE")) {
    static std::once_flag said;  // an explicit choice, so say it (once per process)
    std::call_once(said, [env] { std::cerr << "doblab: DDS profile from DOBLAB_DDS_PROFILE=" << env << "\n"; });
    return env;
  }
  return doblab::data_file("config/dds/loopback.xml");
}

namespace {
std::mutex g_load_mutex;
std::map<std::string, bool> g_loaded;

void load_profiles(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_load_mutex);
  if (g_loaded.count(path)) return;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw ProfileError("DDS profile " + path + ": " +
                       (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  }
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
    throw ProfileError("DDS profile " + path + ": not a valid Fast DDS XML profile file");
  }
  g_loaded[path] = true;
}

GuidPrefix to_prefix(const eprosima::fastrtps::rtps::GuidPrefix_t& g) {
  GuidPrefix p{};
  std::memcpy(p.data(), g.value, p.size());
  return p;
}
}  // namespace

GuidPrefix handle_prefix(const InstanceHandle_t& h) {
  return to_prefix(eprosima::fastrtps::rtps::iHandle2GUID(h).guidPrefix);
}

GuidPrefix writer_prefix(const SampleInfo& info) { return handle_prefix(info.publication_handle); }

// ---- PeerDirectory ----
void PeerDirectory::discovered(const GuidPrefix& p, const std::string& name, const std::string& user_data, bool secure) {
  std::lock_guard<std::mutex> lock(m_);
  PeerInfo& info = peers_[p];
  info.prefix = p;
  info.name = name;
  info.tag = runtime::decode_tag(user_data);
  info.alive = true;
  info.secure = secure;
  generation_.fetch_add(1, std::memory_order_release);
}

void PeerDirectory::unauthorized(const GuidPrefix& p) {
  std::lock_guard<std::mutex> lock(m_);
  PeerInfo& info = peers_[p];
  info.prefix = p;
  info.unauthorized = true;
  generation_.fetch_add(1, std::memory_order_release);
}

void PeerDirectory::gone(const GuidPrefix& p) {
  std::lock_guard<std::mutex> lock(m_);
  auto it = peers_.find(p);
  if (it == peers_.end()) return;
  it->second.alive = false;
  ++it->second.lost_count;
  generation_.fetch_add(1, std::memory_order_release);
}

std::vector<PeerInfo> PeerDirectory::snapshot() const {
  std::lock_guard<std::mutex> lock(m_);
  std::vector<PeerInfo> out;
  for (const auto& [p, info] : peers_) out.push_back(info);
  return out;
}

bool PeerDirectory::try_members(const std::string& role, std::uint64_t run_id, const std::string& digest,
                                std::vector<GuidPrefix>& out, bool alive_only) const {
  std::unique_lock<std::mutex> lock(m_, std::try_to_lock);
  if (!lock.owns_lock()) return false;
  collect(role, run_id, digest, out, alive_only);
  return true;
}

void PeerDirectory::members(const std::string& role, std::uint64_t run_id, const std::string& digest,
                            std::vector<GuidPrefix>& out, bool alive_only) const {
  std::lock_guard<std::mutex> lock(m_);
  collect(role, run_id, digest, out, alive_only);
}

void PeerDirectory::collect(const std::string& role, std::uint64_t run_id, const std::string& digest,
                            std::vector<GuidPrefix>& out, bool alive_only) const {
  out.clear();
  for (const auto& [p, info] : peers_) {
    if ((info.alive || !alive_only) && info.tag && info.tag->role == role && info.tag->run_id == run_id &&
        (digest.empty() || info.tag->digest == digest)) {
      out.push_back(p);
    }
  }
}

int PeerDirectory::alive_members(const std::string& role, std::uint64_t run_id) const {
  std::lock_guard<std::mutex> lock(m_);
  int n = 0;
  for (const auto& [p, info] : peers_) {
    n += info.alive && info.tag && info.tag->role == role && info.tag->run_id == run_id;
  }
  return n;
}

// ---- TrustedWriters ----
// Trust is by participant: every peer that ever joined with the right tag (a node that has just
// left cleanly is still the author of the samples it sent before leaving); liveness is separate.
void TrustedWriters::refresh() {
  const std::uint64_t g = p_.peers().generation();
  if (g == seen_generation_) return;
  if (p_.peers().try_members(role_, run_id_, digest_, members_, false) &&
      p_.peers().try_members(role_, run_id_, digest_, alive_, true)) {
    seen_generation_ = g;
  }
}

bool TrustedWriters::trusted(const GuidPrefix& w) {
  refresh();
  if (std::find(members_.begin(), members_.end(), w) != members_.end()) return true;
  // Not among the members we know: if our view is stale (the discovery thread held the lock),
  // look once more with a blocking lock before calling the sample foreign.
  const std::uint64_t g = p_.peers().generation();
  if (g == seen_generation_) return false;
  p_.peers().members(role_, run_id_, digest_, members_, false);
  p_.peers().members(role_, run_id_, digest_, alive_, true);
  seen_generation_ = g;
  return std::find(members_.begin(), members_.end(), w) != members_.end();
}

bool TrustedWriters::any_alive() {
  refresh();
  return !alive_.empty();
}

namespace {
// This host's IPv4 addresses (getifaddrs), dotted.
std::vector<std::string> host_ipv4_addresses() {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return out;
  for (const ifaddrs* a = list; a; a = a->ifa_next) {
    if (!a->ifa_addr || a->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if (::inet_ntop(AF_INET, &in->sin_addr, text, sizeof text)) out.emplace_back(text);
  }
  ::freeifaddrs(list);
  return out;
}

// A profile's UDPv4 interface whitelist (a host profile's `--self`, core/base/host_profile.hpp)
// must name addresses of this host: Fast DDS would otherwise bind nothing, log a line and wait
// out the match timeout in silence. Refused at once, naming the address and the host's.
void check_whitelist(const DomainParticipantQos& qos, const std::string& profile) {
  const std::vector<std::string> mine = host_ipv4_addresses();
  for (const auto& d : qos.transport().user_transports) {
    const auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(d);
    if (!udp) continue;
    for (const std::string& a : udp->interfaceWhiteList) {
      if (std::find(mine.begin(), mine.end(), a) != mine.end()) continue;
      std::string list;
      for (const std::string& m : mine) list += (list.empty() ? "" : ", ") + m;
      throw ProfileError("DDS profile " + profile + ": its UDPv4 interface whitelist names " + a +
                         ", which is not an address of this host (" + list +
                         "); was the profile written for another host (doblab profile --self)?");
    }
  }
}
}  // namespace

// ---- Participant ----
Participant::Participant(int domain, const std::string& profile, const std::string& name, const std::string& tag,
                         const std::string& partition, std::optional<Credentials> security, bool shared_memory)
    : security_(std::move(security)), partition_(partition) {
  profile_path_ = profile == "loopback" ? default_profile_path() : profile;
  load_profiles(profile_path_);
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("doblab_participant", qos) != ReturnCode_t::RETCODE_OK) {
    throw ProfileError("DDS profile " + profile_path_ +
                       ": has no participant profile named 'doblab_participant' (<participant "
                       "profile_name=\"doblab_participant\">); doblab never falls back to Fast DDS defaults");
  }
  check_whitelist(qos, profile_path_);
  qos.name(name);
  if (!shared_memory) {
    auto& t = qos.transport();
    if (t.use_builtin_transports) {  // builtin = UDPv4 + SHM: keep the UDPv4 part
      t.use_builtin_transports = false;
      t.user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    }
    std::erase_if(t.user_transports, [](const auto& d) {
      return std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(d) != nullptr;
    });
    if (t.user_transports.empty()) {  // a profile of SHM alone: UDPv4 then
      t.user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    }
  }
  if (!tag.empty()) qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(tag.begin(), tag.end()));
  if (security_) add_security_properties(qos, *security_);
  participant_ = factory->create_participant(static_cast<DomainId_t>(domain), qos, this, StatusMask::none());
  if (!participant_ && security_) {
    // The files passed check_credentials, so Fast DDS refused what it alone checks (the grant's
    // validity and domains, the governance rules); its log above says which.
    throw SecurityError("Fast DDS refused the DDS Security credentials of '" + name + "' (role " + security_->role +
                        ") on domain " + std::to_string(domain) + ": permissions " + security_->permissions +
                        ", governance " + security_->governance + ", certificate " + security_->certificate +
                        " (see the Fast DDS error above)");
  }
  if (!participant_) throw TransportError("cannot create DDS participant '" + name + "' on domain " + std::to_string(domain));
  PublisherQos pq = PUBLISHER_QOS_DEFAULT;
  SubscriberQos sq = SUBSCRIBER_QOS_DEFAULT;
  if (!partition.empty()) {
    pq.partition().push_back(partition.c_str());
    sq.partition().push_back(partition.c_str());
  }
  publisher_ = participant_->create_publisher(pq);
  subscriber_ = participant_->create_subscriber(sq);
  session_publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  session_subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_ || !session_publisher_ || !session_subscriber_) {
    throw TransportError("cannot create DDS publisher/subscriber");
  }
}

Participant::~Participant() {
  if (participant_) {
    participant_->set_listener(nullptr);
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

SecurityError Participant::denied(const std::string& topic, const char* action, bool session_scope) const {
  const std::string part = session_scope ? partition_ : std::string();
  return SecurityError("permissions " + security_->permissions + " deny " + security_->role + " " + action + " " +
                       topic + " (partition " + (part.empty() ? "<default>" : "'" + part + "'") +
                       "; governance " + security_->governance + ")");
}

eprosima::fastdds::dds::Subscriber* Participant::every_session_subscriber() {
  if (!every_session_subscriber_) {
    SubscriberQos sq = SUBSCRIBER_QOS_DEFAULT;
    sq.partition().push_back(kEverySession);
    every_session_subscriber_ = participant_->create_subscriber(sq);
    if (!every_session_subscriber_) throw TransportError("cannot create DDS subscriber in partition " + std::string(kEverySession));
  }
  return every_session_subscriber_;
}

GuidPrefix Participant::prefix() const { return to_prefix(participant_->guid().guidPrefix); }

void Participant::on_participant_discovery(DomainParticipant*, ParticipantDiscoveryInfo&& info) {
  const GuidPrefix p = to_prefix(info.info.m_guid.guidPrefix);
  switch (info.status) {
    case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
    case ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT: {
      const auto& ud = info.info.m_userData.data_vec();
      peers_.discovered(p, info.info.m_participantName.to_string(), std::string(ud.begin(), ud.end()),
                        !info.info.identity_token_.class_id().empty());
      break;
    }
    case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
    case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
      peers_.gone(p);
      break;
    default: break;
  }
}

// A remote participant our security plugin did not authenticate (it has no or another PKI's
// identity): remembered so that a match timeout can say so (describe_domain).
void Participant::onParticipantAuthentication(DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  if (info.status == eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) {
    peers_.unauthorized(to_prefix(info.guid.guidPrefix));
  }
}

Topic* Participant::topic(const std::string& name, TypeSupport type) {
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  if (!participant_->find_type(type.get_type_name())) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw TransportError("cannot register DDS type " + type.get_type_name());
    }
  }
  Topic* t = participant_->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (!t) throw TransportError("cannot create DDS topic " + name);
  topics_[name] = t;
  return t;
}

}  // namespace doblab::transport
