// Fast DDS participant factory (docs/design.md §3, §4). By default loads config/dds/loopback.xml and
// creates the participant from its `doblab_participant` profile (UDPv4 + SHM on 127.0.0.1,
// unicast discovery, short initial announcements, a 1.5 s lease). A user XML profile must have
// that participant profile too: a missing file or profile is a ProfileError (exit 2), never a
// fall-back to Fast DDS defaults (which multicast on every interface).
//
// Sessions: the participant carries its peer tag (core/scenario/session.hpp) in its user data,
// and its loop/record publisher and subscriber live in the session's partition "doblab.<run id>";
// the session topic uses a second publisher/subscriber in the default partition. Every remote
// participant's tag is kept in a PeerDirectory, from which the nodes learn whom to trust and
// when a peer is gone (lease expired or participant removed: DDS says so).
//
// Security (docs/design.md §10, transport/security.hpp): given Credentials, the participant loads the
// DDS Security plugins with them; a writer or reader that its permissions refuse (Fast DDS
// returns no entity) is a SecurityError naming the permissions file, the role and the topic.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <array>
#include <atomic>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/runtime/ports.hpp"
#include "core/scenario/session.hpp"
#include "transport/security.hpp"

namespace doblab::transport {

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// Bad profile input (missing file, no doblab_participant profile): exit 2.
class ProfileError : public TransportError {
 public:
  using TransportError::TransportError;
};

// Bad or refused DDS Security credentials (transport/security.hpp): exit 2, naming the file.
class SecurityError : public ProfileError {
 public:
  using ProfileError::ProfileError;
};

// The peers never appeared within the match timeout: exit 3.
class NoPeerError : public TransportError {
 public:
  using TransportError::TransportError;
};

// Topic names, types and QoS: transport/topics.hpp.

std::string default_profile_path();

using GuidPrefix = runtime::WriterId;  // a participant's DDS GUID prefix
GuidPrefix writer_prefix(const eprosima::fastdds::dds::SampleInfo& info);
GuidPrefix handle_prefix(const eprosima::fastdds::dds::InstanceHandle_t& h);

struct PeerInfo {
  GuidPrefix prefix{};
  std::string name;                     // participant name (doblab-plant, ...)
  std::optional<runtime::PeerTag> tag;  // nullopt: not a doblab node (a stranger)
  bool alive = false;
  std::int64_t lost_count = 0;  // how often DDS reported it gone
  bool secure = false;          // its announcement carries a DDS Security identity token
  bool unauthorized = false;    // our security plugin refused it (unsecured, or another PKI)
};

class PeerDirectory {
 public:
  void discovered(const GuidPrefix& p, const std::string& name, const std::string& user_data, bool secure = false);
  void unauthorized(const GuidPrefix& p);
  void gone(const GuidPrefix& p);
  std::uint64_t generation() const { return generation_.load(std::memory_order_acquire); }
  std::vector<PeerInfo> snapshot() const;
  // Prefixes of the live peers with this role in this session; false if the lock was busy
  // (the caller keeps its previous answer: never blocks on the discovery thread).
  bool try_members(const std::string& role, std::uint64_t run_id, const std::string& digest,
                   std::vector<GuidPrefix>& out, bool alive_only = true) const;
  void members(const std::string& role, std::uint64_t run_id, const std::string& digest,
               std::vector<GuidPrefix>& out, bool alive_only = true) const;  // blocking
  int alive_members(const std::string& role, std::uint64_t run_id) const;

 private:
  void collect(const std::string& role, std::uint64_t run_id, const std::string& digest,
               std::vector<GuidPrefix>& out, bool alive_only) const;
  mutable std::mutex m_;
  std::map<GuidPrefix, PeerInfo> peers_;
  std::atomic<std::uint64_t> generation_{0};
};

// The partition pattern of every session (Fast DDS matches partitions as fnmatch patterns).
inline constexpr const char* kEverySession = "doblab.*";

class Participant : private eprosima::fastdds::dds::DomainParticipantListener {
 public:
  // profile: "loopback" or the path of a Fast DDS XML file; tag: peer tag in the user data;
  // partition: "" = the default partition for the loop/record publisher and subscriber;
  // security: DDS Security with these (checked) credentials, none = an unsecured participant;
  // shared_memory false: the profile's transports without SHM (the launcher: a SIGKILLed
  // process cannot remove its segment, and its few session messages do not need one).
  Participant(int domain, const std::string& profile, const std::string& name, const std::string& tag = "",
              const std::string& partition = "", std::optional<Credentials> security = std::nullopt,
              bool shared_memory = true);
  ~Participant() override;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  // Default partition: the session topic only.
  eprosima::fastdds::dds::Publisher* session_publisher() const { return session_publisher_; }
  eprosima::fastdds::dds::Subscriber* session_subscriber() const { return session_subscriber_; }
  // In every session's partition (kEverySession): made on first use.
  eprosima::fastdds::dds::Subscriber* every_session_subscriber();
  // Registers the type on first use and returns the topic.
  eprosima::fastdds::dds::Topic* topic(const std::string& name, eprosima::fastdds::dds::TypeSupport type);
  const PeerDirectory& peers() const { return peers_; }
  GuidPrefix prefix() const;
  const std::string& profile_path() const { return profile_path_; }
  const std::optional<Credentials>& security() const { return security_; }
  const std::string& partition() const { return partition_; }
  // The SecurityError for an endpoint that Fast DDS refused to create ("publishing"/"subscribing").
  SecurityError denied(const std::string& topic, const char* action, bool session_scope) const;

 private:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;

  PeerDirectory peers_;
  std::string profile_path_;
  std::optional<Credentials> security_;
  std::string partition_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::Publisher* session_publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* session_subscriber_ = nullptr;
  eprosima::fastdds::dds::Subscriber* every_session_subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

// Which writers a node accepts samples from: those of the participants that joined its session
// with `role` (alive or since gone). Refreshed lock-free when the directory's generation changes (try-lock; on contention
// the previous set is kept for this sample).
class TrustedWriters : public runtime::PeerTrust {
 public:
  TrustedWriters(const Participant& p, std::string role, std::uint64_t run_id, std::string digest)
      : p_(p), role_(std::move(role)), run_id_(run_id), digest_(std::move(digest)) {}
  bool trusted(const eprosima::fastdds::dds::SampleInfo& info) { return trusted(writer_prefix(info)); }
  bool trusted(const GuidPrefix& writer) override;
  // Is any member alive? (refreshes first)
  bool any_alive() override;

 private:
  void refresh();
  const Participant& p_;
  std::string role_;
  std::uint64_t run_id_;
  std::string digest_;
  std::uint64_t seen_generation_ = ~0ULL;
  std::vector<GuidPrefix> members_;  // ever joined: whose samples are accepted
  std::vector<GuidPrefix> alive_;    // alive now
};

}  // namespace doblab::transport
