#include "core/runtime/robot_realtime_driver.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace doblab::runtime {

RobotRealtimeDriver::RobotRealtimeDriver(const Scenario& s, RobotPlant& robot, RobotPlantPorts& p,
                                         BatchInbox<CommandMsg>& commands)
    : robot_(robot),
      p_(p),
      commands_(commands),
      ts_ns_(std::llround(s.sample_time * 1e9)),
      spin_ns_(std::llround(s.realtime.spin_us * 1e3)),
      joints_(robot.size()),
      samples_(robot.size()) {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    joints_[i].line = std::make_unique<DelayLine<PlantEngine::Arrival>>(robot.scenario(i), FaultPath::command);
    joints_[i].pending.reserve(64);
  }
  batch_.reserve(kBatch);
}

int RobotRealtimeDriver::run() {
  Clock& clock = p_.clock;
  const std::int64_t t0 = clock.now_ns() + kStartDelayNs;
  std::int64_t last_deadline = t0;
  bool have_records = false;
  for (std::int64_t j = 0; !clock.stop_requested(); ++j) {
    const std::int64_t deadline = t0 + j * ts_ns_;
    const std::int64_t wake = clock.wake_at(deadline, spin_ns_);
    const bool overrun = wake - deadline > ts_ns_;
    if (j > 0) {
      close_intervals(last_deadline, deadline);  // interval j−1 of every joint
      have_records = true;
      robot_.advance();
      if (robot_.finished()) break;
    }
    last_deadline = deadline;
    publish_states(deadline);
    // Bookkeeping of sample j−1 only after the states j are out: it never delays the loop.
    for (std::size_t i = 0; have_records && i < joints_.size(); ++i) p_.telemetry[i]->push(joints_[i].last);
    have_records = false;
    for (std::size_t i = 0; i < joints_.size(); ++i) {
      if (overrun) robot_.joint(i).count_overrun();
      robot_.joint(i).set_period_error(wake - deadline);
    }
    p_.progress.set_k(robot_.k());
    if (robot_.any_diverged()) {
      for (std::size_t i = 0; i < joints_.size(); ++i) p_.telemetry[i]->push(robot_.joint(i).end_interval());
      break;
    }
  }
  for (std::size_t i = 0; have_records && i < joints_.size(); ++i) p_.telemetry[i]->push(joints_[i].last);
  return clock.stop_requested() ? 130 : 0;
}

// Interval [from_ns, deadline) of every joint: the commands effective in it.
void RobotRealtimeDriver::close_intervals(std::int64_t from_ns, std::int64_t deadline) {
  admit_arrivals();
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    Joint& jt = joints_[i];
    while (jt.line->pop_due(deadline, due_)) {
      due_.sample.effective_ns = due_.release_ns;
      jt.pending.push_back(due_.sample);
    }
    jt.last = robot_.joint(i).apply_realtime(jt.pending, from_ns, deadline, ts_ns_);
  }
}

void RobotRealtimeDriver::publish_states(std::int64_t deadline) {
  for (std::size_t i = 0; i < joints_.size(); ++i) samples_[i] = robot_.joint(i).begin_sample();
  for (std::size_t i = 0; i < joints_.size() && !robot_.any_diverged(); ++i) {
    const PlantEngine& e = robot_.joint(i);
    p_.states.publish({e.axis(), e.k(), e.t(), samples_[i].m.q, samples_[i].m.v, deadline});
  }
  const bool alive = p_.controllers.any_alive();
  if (alive != alive_) {
    alive_ = alive;
    p_.events.event(alive ? "peer_back" : "peer_lost", robot_.k(), nlohmann::json{{"peer", "controller"}, {"t", robot_.t()}}.dump());
  }
}

// The arrivals since the last period enter their joint's delay line (the link model may lose them).
void RobotRealtimeDriver::admit_arrivals() {
  commands_.take_all(batch_);
  for (const Arrival<CommandMsg>& a : batch_) {
    const std::size_t i = a.sample.axis < joints_.size() ? a.sample.axis : 0;  // joint 0 rejects a foreign axis
    joints_[i].line->admit(a.sample.k, {a.sample, p_.controllers.trusted(a.writer), 0}, a.at_ns);
  }
}

}  // namespace doblab::runtime
