#include "core/runtime/robot_lockstep_driver.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace doblab::runtime {

RobotLockstepDriver::RobotLockstepDriver(const Scenario& s, RobotPlant& robot, RobotPlantPorts& p,
                                         Inbox<CommandMsg>& commands, FaultGate& faults)
    : robot_(robot),
      p_(p),
      commands_(commands),
      faults_(faults),
      lost_pace_ns_(std::max<std::int64_t>(1'000'000, std::llround(s.sample_time * 1e9))),
      recent_(robot.size()),
      samples_(robot.size()) {}

int RobotLockstepDriver::run() {
  Clock& clock = p_.clock;
  const std::size_t n = robot_.size();
  while (!robot_.finished() && !clock.stop_requested()) {
    p_.progress.set_k(robot_.k());
    if (const auto rc = fault_gate_exit(faults_, clock, p_.log, p_.events, robot_.k(), robot_.t())) return *rc;
    std::vector<PlantEngine::Sample>& smp = samples_;
    for (std::size_t i = 0; i < n; ++i) smp[i] = robot_.joint(i).begin_sample();
    if (robot_.any_diverged()) {
      for (std::size_t i = 0; i < n; ++i) p_.telemetry[i]->push(robot_.joint(i).end_interval());
      break;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!smp[i].publish) continue;
      const PlantEngine& j = robot_.joint(i);
      const StateMsg st{j.axis(), j.k(), j.t(), smp[i].m.q, smp[i].m.v, clock.now_ns()};
      p_.states.publish(st);
      recent_[i].put(st.k, st);
    }
    await_commands();
    drain();
    for (std::size_t i = 0; i < n; ++i) p_.telemetry[i]->push(robot_.joint(i).end_interval());
    robot_.advance();
  }
  return clock.stop_requested() ? 130 : 0;
}

bool RobotLockstepDriver::awaiting() const {
  for (std::size_t i = 0; i < robot_.size(); ++i) {
    if (robot_.joint(i).awaited()) return true;
  }
  return false;
}

void RobotLockstepDriver::await_commands() {
  Clock& clock = p_.clock;
  std::int64_t backoff_ns = kFirstBackoffNs;
  while (true) {
    drain();
    if (!awaiting() || clock.stop_requested()) return;
    const bool alive = p_.controllers.any_alive();
    if (alive != alive_) {
      alive_ = alive;
      p_.log << "doblab-plant: " << (alive ? "a controller of the session is back" : "no controller of the session is alive")
             << " (DDS) at t=" << robot_.t() << " s\n";
      p_.events.event(alive ? "peer_back" : "peer_lost", robot_.k(), nlohmann::json{{"peer", "controller"}, {"t", robot_.t()}}.dump());
    }
    if (!alive) {
      for (std::size_t i = 0; i < robot_.size(); ++i) {
        if (robot_.joint(i).awaited()) robot_.joint(i).peer_lost();
      }
      clock.sleep_until_ns(clock.now_ns() + lost_pace_ns_);
      continue;
    }
    if (commands_.wait(backoff_ns)) continue;
    drain();
    if (!awaiting()) return;
    resend_awaited();
    backoff_ns = std::min(backoff_ns * 2, kMaxBackoffNs);
  }
}

// Every awaiting joint's state again: idempotent, its controller answers it again.
void RobotLockstepDriver::resend_awaited() {
  for (std::size_t i = 0; i < robot_.size(); ++i) {
    const auto awaited = robot_.joint(i).awaited();
    if (!awaited) continue;
    if (const StateMsg* old = recent_[i].find(*awaited)) {
      p_.states.publish(*old);
      ++states_resent_;
    }
  }
}

void RobotLockstepDriver::drain() {
  Arrival<CommandMsg> a;
  while (commands_.take(a)) {
    const std::size_t i = a.sample.axis < robot_.size() ? a.sample.axis : 0;  // joint 0 rejects a foreign axis
    robot_.joint(i).offer(a.sample, p_.controllers.trusted(a.writer), p_.clock.now_ns());
  }
}

}  // namespace doblab::runtime
