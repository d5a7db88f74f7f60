#include "session/plant_events.hpp"

#include <nlohmann/json.hpp>

#include "transport/qos.hpp"

namespace doblab::transport {

PlantEvents::PlantEvents(Participant& p, const Scenario& s, const SessionIdentity& id, EventWriter& ours)
    : reader_(p, EventTopic::name, EventTopic::reader_qos(s)), plants_(p, "plant", id.run_id, id.digest), ours_(ours) {}

bool PlantEvents::poll(const std::function<void()>& before_fault) {
  msg::Event e;
  eprosima::fastdds::dds::SampleInfo info;
  while (reader_.take(e, info)) {
    if (e.source() != "plant" || (e.kind() != "end" && e.kind() != "fault_hold")) continue;
    if (!plants_.trusted(info)) {
      ++foreign_;
      continue;
    }
    if (e.kind() == "end") {
      ended_ = true;
      continue;
    }
    const auto d = nlohmann::json::parse(e.detail(), nullptr, false);
    if (!d.is_object() || d.value("node", "") != "controller" || !d.contains("step")) continue;
    const std::string action = d.value("action", "");
    if (action != "kill" && action != "stop") continue;
    before_fault();
    publish_event(ours_, runtime::kAxis, "controller", "fault_ready", e.k(),
                  nlohmann::json{{"step", d["step"]}, {"action", action}}.dump());
    ours_.wait_acknowledged(std::chrono::seconds(2));
  }
  return ended_;
}

}  // namespace doblab::transport
