// Fast DDS participant factory (DESIGN.md §4). By default loads config/dds/loopback.xml and
// creates the participant from its `doblab_participant` profile (UDPv4 + SHM on 127.0.0.1,
// unicast discovery, short initial announcements). A user XML profile may be given instead; its
// `doblab_participant` profile is used if present, else its default participant profile.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <stdexcept>
#include <string>

namespace doblab::transport {

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Topic names are part of the interface (DESIGN.md §3).
inline constexpr const char* kStateTopic = "doblab/state";
inline constexpr const char* kCommandTopic = "doblab/command";
inline constexpr const char* kTelemetryTopic = "doblab/telemetry";
inline constexpr const char* kControllerStatusTopic = "doblab/controller_status";
inline constexpr const char* kEventTopic = "doblab/event";

std::string default_profile_path();

class Participant {
 public:
  // profile: "loopback" or the path of a Fast DDS XML file.
  Participant(int domain, const std::string& profile, const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  // Registers the type on first use and returns the topic.
  eprosima::fastdds::dds::Topic* topic(const std::string& name, eprosima::fastdds::dds::TypeSupport type);

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace doblab::transport
