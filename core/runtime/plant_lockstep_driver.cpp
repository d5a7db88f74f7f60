#include "core/runtime/plant_lockstep_driver.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace doblab::runtime {

PlantLockstepDriver::PlantLockstepDriver(const Scenario& s, PlantEngine& e, PlantPorts& p, Inbox<CommandMsg>& commands,
                                         FaultGate& faults)
    : e_(e),
      p_(p),
      commands_(commands),
      faults_(faults),
      watch_(e, p),
      // Resends also with a hot standby: its answer to a state sent before the takeover was
      // dropped by the ownership filter; it answers the resend again (idempotent).
      resend_(s.network.lockstep_qos == LockstepQos::best_effort || s.controller.standby),
      lost_pace_ns_(std::max<std::int64_t>(1'000'000, std::llround(s.sample_time * 1e9))) {}

std::optional<int> fault_gate_exit(FaultGate& gate, Clock& clock, std::ostream& log, EventSink& events, std::int64_t k,
                                   double t) {
  if (gate.hold_at(k)) return std::nullopt;
  if (clock.stop_requested()) return 130;
  log << "doblab-plant: the launcher executing the fault timeline is gone (DDS): stopping at t=" << t << " s\n";
  events.event("error", k, nlohmann::json{{"why", "launcher gone during a process fault"}, {"t", t}}.dump());
  return 4;
}

int PlantLockstepDriver::run() {
  Clock& clock = p_.clock;
  while (!e_.finished() && !clock.stop_requested()) {
    p_.progress.set_k(e_.k());
    if (const auto rc = fault_gate_exit(faults_, clock, p_.log, p_.events, e_.k(), e_.t())) return *rc;
    const PlantEngine::Sample smp = e_.begin_sample();
    if (e_.diverged()) {
      p_.telemetry.push(e_.end_interval());
      break;
    }
    if (smp.publish) {
      const StateMsg st{kAxis, e_.k(), e_.t(), smp.m.q, smp.m.v, clock.now_ns()};
      p_.states.publish(st);
      if (resend_) recent_.put(st.k, st);
    }
    await_commands();
    drain();
    p_.telemetry.push(e_.end_interval());
    e_.advance();
  }
  return clock.stop_requested() ? 130 : 0;
}

void PlantLockstepDriver::await_commands() {
  Clock& clock = p_.clock;
  std::int64_t backoff_ns = kFirstBackoffNs;
  while (auto awaited = e_.awaited()) {
    drain();
    if (e_.awaited() != awaited) continue;
    if (clock.stop_requested()) return;
    if (!watch_.alive()) {
      e_.peer_lost();
      clock.sleep_until_ns(clock.now_ns() + lost_pace_ns_);
      continue;
    }
    if (commands_.wait(backoff_ns)) continue;
    drain();
    if (e_.awaited() != awaited) continue;
    if (const StateMsg* old = resend_ ? recent_.find(*awaited) : nullptr) {
      p_.states.publish(*old);  // idempotent: the controller answers it again
      ++states_resent_;
    }
    backoff_ns = std::min(backoff_ns * 2, kMaxBackoffNs);
  }
}

void PlantLockstepDriver::drain() {
  Arrival<CommandMsg> a;
  while (commands_.take(a)) {
    const bool trusted = p_.controllers.trusted(a.writer);
    if (e_.offer(a.sample, trusted, p_.clock.now_ns()) == Offer::applied) watch_.applied_from(a.writer);
  }
}

}  // namespace doblab::runtime
