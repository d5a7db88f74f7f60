#include "session/launcher_link.hpp"

#include "core/runtime/ports.hpp"

#include <iostream>

namespace doblab::transport {

LauncherLink::LauncherLink(const Scenario& s, const SessionIdentity& id)
    : id_(id),
      domain_(s.network.domain),
      dds_(s.network.domain, s.network.profile, "doblab-launcher", runtime::encode_tag(id.tag("launcher")),
           id.partition(), credentials(s.network.security, "launcher", s.network.domain), /*shared_memory=*/false),
      session_r_(dds_, SessionTopic::name, SessionTopic::reader_qos(), nullptr, Scope::default_partition),
      progress_r_(dds_, ProgressTopic::name, ProgressTopic::reader_qos()),
      event_r_(dds_, EventTopic::name, EventTopic::reader_qos(s)),
      event_w_(dds_, EventTopic::name, EventTopic::writer_qos(s)),
      checkpoint_r_(s.faults.has_warm_restart()
                        ? std::make_unique<CheckpointReader>(dds_, CheckpointTopic::name, CheckpointTopic::reader_qos())
                        : nullptr),
      plants_(dds_, "plant", id.run_id, id.digest),
      controllers_(dds_, "controller", id.run_id, id.digest),
      monitors_(dds_, "monitor", id.run_id, id.digest) {}

std::int64_t LauncherLink::poll() {
  msg::Session s;
  eprosima::fastdds::dds::SampleInfo info;
  while (session_r_.take(s, info)) {
    if (s.run_id() == id_.run_id && plants_.trusted(info)) {
      k_ = std::max(k_, s.k());  // 0 at the start, the last k when finished
    } else if (s.run_id() != id_.run_id && s.state() == "running" && others_.insert(s.run_id()).second) {
      // Sessions never mix (partitions), but they share the machine and the middleware.
      std::cerr << "doblab run: warning: another session is live on domain " << domain_ << ": "
                << runtime::run_id_text(s.run_id()) << " (" << s.name() << ", " << s.mode() << ", host " << s.host()
                << ")\n";
    }
  }
  msg::Progress g;
  while (progress_r_.take(g, info)) {
    if (g.run_id() == id_.run_id && plants_.trusted(info)) k_ = std::max(k_, g.k());
  }
  msg::Checkpoint c;
  while (checkpoint_r_ && checkpoint_r_->take(c, info)) {
    if (!controllers_.trusted(info)) continue;
    if (const auto state = state_from_values(c.state()); state && c.k() >= 0) checkpoint_ = ControllerCheckpoint{c.k(), *state};
  }
  msg::Event e;
  while (event_r_.take(e, info)) {
    if (e.kind() != "end" && e.kind() != "fault_hold" && e.kind() != "fault_ready") continue;
    const auto detail = nlohmann::json::parse(e.detail(), nullptr, false);
    if (detail.is_discarded()) continue;
    if (e.kind() == "fault_ready") {
      const bool member = (e.source() == "controller" && controllers_.trusted(info)) ||
                          (e.source() == "monitor" && monitors_.trusted(info));
      if (member && detail.contains("step") && detail["step"].is_number_unsigned()) {
        ready_.insert(detail["step"].get<std::size_t>());
      }
      continue;
    }
    if (e.kind() == "fault_hold") {
      if (e.source() == "plant" && plants_.trusted(info) && detail.contains("step") &&
          detail["step"].is_number_unsigned()) {
        holds_.insert(detail["step"].get<std::size_t>());
      }
      continue;
    }
    if (e.axis() >= kMaxAxes) continue;  // not a joint of any scenario
    if (e.source() == "plant" && plants_.trusted(info)) plant_end_ = plant_ends_[e.axis()] = detail;
    if (e.source() == "controller" && controllers_.trusted(info)) controller_end_ = controller_ends_[e.axis()] = detail;
  }
  return k_;
}

void LauncherLink::done(std::size_t step, std::int64_t k, const nlohmann::json& detail) {
  nlohmann::json d = detail;
  d["step"] = step;
  publish_event(event_w_, runtime::kAxis, "launcher", "fault_done", k, d.dump());
}

std::vector<GuidPrefix> LauncherLink::members(const std::string& role, bool all) {
  std::vector<GuidPrefix> out;
  dds_.peers().members(role, id_.run_id, id_.digest, out, !all);
  return out;
}

}  // namespace doblab::transport
