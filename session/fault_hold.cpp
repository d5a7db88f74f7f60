#include "session/fault_hold.hpp"

#include <nlohmann/json.hpp>
#include <thread>

namespace doblab::transport {

FaultHold::FaultHold(Participant& p, const Scenario& s, const SessionIdentity& id)
    : p_(p),
      id_(id),
      steps_(s.faults.process_steps()),
      event_r_(p, EventTopic::name, EventTopic::reader_qos(s)),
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
    if (!d.is_object() || !d.contains("step") || !d["step"].is_number_unsigned()) continue;
    const auto step = d["step"].get<std::size_t>();
    if (step >= steps_.size() || !done_.insert(static_cast<std::int64_t>(step)).second) continue;
    const auto flushed = d.find("records_flushed");
    if (flushed != d.end() && flushed->is_boolean() && !flushed->get<bool>() && !unconfirmed_) {
      const ProcessStep& s = steps_[step];
      unconfirmed_ = "doblab-" + s.node + " did not confirm within 5 s that it had handed on its records before its " +
                     to_string(s.action) + " at k " + std::to_string(s.k) + " (what it held may be lost)";
    }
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

bool FaultHold::hold_at(std::int64_t k, const Hooks& h) {
  while (const ProcessStep* due_step = due(k)) {
    const ProcessStep step = *due_step;
    std::vector<GuidPrefix> before;
    p_.peers().members(step.node, id_.run_id, id_.digest, before, /*alive_only=*/false);
    h.announce(step, next_);
    if (!wait_done(h.stop)) return false;
    const bool restarted = step.action == ProcessAction::restart_cold || step.action == ProcessAction::restart_warm;
    if ((restarted || step.action == ProcessAction::resume) &&
        !wait_rejoined(step.node, restarted ? before : std::vector<GuidPrefix>{}, h)) {
      return false;
    }
  }
  return true;
}

// The node's new participant (not one of `old`) is alive and subscribed.
bool FaultHold::wait_rejoined(const std::string& node, const std::vector<GuidPrefix>& old, const Hooks& h) {
  std::vector<GuidPrefix> alive, fresh;
  while (!h.stop()) {
    p_.peers().members(node, id_.run_id, id_.digest, alive);
    fresh.clear();
    for (const auto& p : alive) {
      if (std::find(old.begin(), old.end(), p) == old.end()) fresh.push_back(p);
    }
    if (!fresh.empty() && h.subscribed(node, fresh)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // its writers match ours too
      return true;
    }
    if (!launcher_present()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

}  // namespace doblab::transport
