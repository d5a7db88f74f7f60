#include "transport/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>
#include <filesystem>
#include <mutex>

namespace doblab::transport {

using namespace eprosima::fastdds::dds;

std::string default_profile_path() {
  if (const char* env = std::getenv("DOBLAB_DDS_PROFILE")) return env;
  return std::string(DOBLAB_SOURCE_DIR) + "/config/dds/loopback.xml";
}

namespace {
std::mutex g_load_mutex;
std::map<std::string, bool> g_loaded;

void load_profiles(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_load_mutex);
  if (g_loaded.count(path)) return;
  if (!std::filesystem::exists(path)) throw TransportError("DDS profile not found: " + path);
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
    throw TransportError("cannot load DDS XML profile " + path);
  }
  g_loaded[path] = true;
}
}  // namespace

Participant::Participant(int domain, const std::string& profile, const std::string& name) {
  const std::string path = profile == "loopback" ? default_profile_path() : profile;
  load_profiles(path);
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("doblab_participant", qos) != ReturnCode_t::RETCODE_OK) {
    if (profile == "loopback") throw TransportError(path + ": has no 'doblab_participant' profile");
    factory->get_default_participant_qos(qos);
  }
  qos.name(name);
  participant_ = factory->create_participant(static_cast<DomainId_t>(domain), qos);
  if (!participant_) throw TransportError("cannot create DDS participant '" + name + "' on domain " + std::to_string(domain));
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw TransportError("cannot create DDS publisher/subscriber");
}

Participant::~Participant() {
  if (participant_) {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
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
