#include "transport/launcher_link.hpp"

#include <iostream>

namespace doblab::transport {

LauncherLink::LauncherLink(const Scenario& s, const SessionIdentity& id)
    : id_(id),
      domain_(s.network.domain),
      dds_(s.network.domain, s.network.profile, "doblab-launcher", runtime::encode_tag(id.tag("launcher")),
           id.partition()),
      session_r_(dds_, kSessionTopic, session_reader_qos(), nullptr, Scope::default_partition),
      event_r_(dds_, kEventTopic, event_reader_qos()),
      plants_(dds_, "plant", id.run_id, id.digest),
      controllers_(dds_, "controller", id.run_id, id.digest) {}

std::int64_t LauncherLink::poll() {
  msg::Session s;
  eprosima::fastdds::dds::SampleInfo info;
  while (session_r_.take(s, info)) {
    if (s.run_id() == id_.run_id && plants_.trusted(info)) {
      k_ = std::max(k_, s.k());
    } else if (s.run_id() != id_.run_id && s.state() == "running" && others_.insert(s.run_id()).second) {
      // Sessions never mix (partitions), but they share the machine and the middleware.
      std::cerr << "doblab run: warning: another session is live on domain " << domain_ << ": "
                << runtime::run_id_text(s.run_id()) << " (" << s.name() << ", " << s.mode() << ", host " << s.host()
                << ")\n";
    }
  }
  msg::Event e;
  while (event_r_.take(e, info)) {
    if (e.kind() != "end") continue;
    const auto detail = nlohmann::json::parse(e.detail(), nullptr, false);
    if (detail.is_discarded()) continue;
    if (e.source() == "plant" && plants_.trusted(info)) plant_end_ = detail;
    if (e.source() == "controller" && controllers_.trusted(info)) controller_end_ = detail;
  }
  return k_;
}

}  // namespace doblab::transport
