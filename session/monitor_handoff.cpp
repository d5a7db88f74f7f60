#include "session/monitor_handoff.hpp"

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>

#include "transport/qos.hpp"

namespace doblab::transport {

namespace {

bool killed_in_lockstep(const Scenario& s) {
  if (s.mode != TimingMode::lockstep) return false;
  const auto steps = s.faults.process_steps();
  return std::any_of(steps.begin(), steps.end(),
                     [](const ProcessStep& st) { return st.node == "monitor" && st.action == ProcessAction::kill; });
}

}  // namespace

MonitorHandoff::MonitorHandoff(Participant& p, const Scenario& s) : self_(p.prefix()) {
  if (killed_in_lockstep(s)) w_ = std::make_unique<EventWriter>(p, EventTopic::name, EventTopic::writer_qos(s));
}

bool MonitorHandoff::own(const msg::Event& e, const eprosima::fastdds::dds::SampleInfo& info, TrustedWriters& plants) {
  if (!w_) return false;
  if (writer_prefix(info) == self_) return true;
  if (e.kind() != "fault_hold" || e.source() != "plant" || !plants.trusted(info)) return false;
  const auto d = nlohmann::json::parse(e.detail(), nullptr, false);
  if (!d.is_object() || d.value("node", "") != "monitor" || d.value("action", "") != "kill") return false;
  const auto step = d.find("step");
  if (step != d.end() && step->is_number_unsigned()) holds_.push_back({step->get<std::uint64_t>(), e.k()});
  return false;
}

void MonitorHandoff::answer(const std::function<bool()>& rows_written) {
  if (holds_.empty() || !rows_written()) return;
  for (const Hold& h : holds_) {
    publish_event(*w_, runtime::kAxis, "monitor", "fault_ready", h.k, nlohmann::json{{"step", h.step}, {"action", "kill"}}.dump());
  }
  holds_.clear();
  w_->wait_acknowledged(std::chrono::seconds(2));
}

}  // namespace doblab::transport
