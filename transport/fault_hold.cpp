#include "transport/fault_hold.hpp"

#include <nlohmann/json.hpp>

namespace doblab::transport {

FaultHold::FaultHold(Participant& p, const Scenario& s, const SessionIdentity& id)
    : steps_(s.faults.process_steps()),
      event_r_(p, kEventTopic, event_reader_qos(s)),
      launchers_(p, "launcher", id.run_id, id.digest) {}

const ProcessStep* FaultHold::due(std::int64_t k) const {
  return next_ < steps_.size() && steps_[next_].k <= k ? &steps_[next_] : nullptr;
}

void FaultHold::take_done() {
  msg::Event e;
  eprosima::fastdds::dds::SampleInfo info;
  while (event_r_.take(e, info)) {
    if (e.kind() != "fault_done" || e.source() != "launcher" || !launchers_.trusted(info)) continue;
    const auto d = nlohmann::json::parse(e.detail(), nullptr, false);
    if (d.is_object() && d.contains("step") && d["step"].is_number_integer()) done_.insert(d["step"].get<std::int64_t>());
  }
}

bool FaultHold::wait_done(const std::function<bool()>& stop) {
  const auto step = static_cast<std::int64_t>(next_);
  while (!stop()) {
    take_done();
    if (done_.count(step)) {
      ++next_;
      return true;
    }
    if (!launchers_.any_alive()) return false;
    event_r_.wait(std::chrono::milliseconds(20));
  }
  return false;
}

bool FaultHold::launcher_present() { return launchers_.any_alive(); }

}  // namespace doblab::transport
