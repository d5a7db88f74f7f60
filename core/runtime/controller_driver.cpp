#include "core/runtime/controller_driver.hpp"

#include <algorithm>

namespace doblab::runtime {

ControllerDriver::ControllerDriver(const Scenario& s, ControllerEngine& e, ControllerPorts& p)
    : e_(e),
      p_(p),
      line_(s, FaultPath::state),
      delayed_(s.mode == TimingMode::realtime && (s.network.state_delay.nominal_samples() > 0.0 || line_.impaired())) {
  batch_.reserve(1024);
}

void ControllerDriver::on_state(const StateMsg& st, const WriterId& writer, std::int64_t arrival_ns) {
  std::lock_guard<std::mutex> lock(m_);
  e_.count_received();
  handle(st, p_.plants.trusted(writer), arrival_ns);
}

void ControllerDriver::handle(const StateMsg& st, bool trusted, std::int64_t arrival_ns) {
  const ControllerReply r = e_.on_state(st, trusted, arrival_ns, [this] { return p_.clock.now_ns(); });
  if (r.kind == ControllerReply::rejected) return;
  p_.commands.publish(r.command);
  if (r.kind != ControllerReply::answer) return;  // a resend: the same command again, nothing new
  if (p_.checkpoints) p_.checkpoints->publish(e_.checkpoint());
  p_.status.push(r.record);
}

bool ControllerDriver::plants_alive() {
  std::lock_guard<std::mutex> lock(m_);
  return p_.plants.any_alive();
}

int ControllerDriver::run() {
  Clock& clock = p_.clock;
  std::int64_t lost_since = -1;
  while (!clock.stop_requested() && !p_.plant.ended()) {
    if (delayed_) {
      release_due(clock.now_ns() + kPassNs);
    } else {
      p_.plant.wait(kPassNs);
    }
    const std::int64_t now = clock.now_ns();
    if (plants_alive()) {
      lost_since = -1;
    } else if (lost_since < 0) {
      lost_since = now;
    } else if (now - lost_since > kPlantLostLimitNs) {
      p_.log << "doblab-controller: the session's plant is gone (DDS lease expired) for " << (now - lost_since) / 1e9
             << " s\n";
      return 1;
    }
  }
  if (delayed_) release_due(clock.now_ns(), true);
  return clock.stop_requested() ? 130 : 0;
}

// Delayed path: held states are released at arrival + drawn delay, in order; polls every
// 200 µs at most (or sleeps to the next release), until `until_ns`; `flush` releases all now.
void ControllerDriver::release_due(std::int64_t until_ns, bool flush) {
  Clock& clock = p_.clock;
  while (true) {
    p_.delayed_states.take_all(batch_);
    for (const Arrival<StateMsg>& a : batch_) {
      std::lock_guard<std::mutex> lock(m_);
      e_.count_received();
      if (!line_.admit(a.sample.k, {a.sample, p_.plants.trusted(a.writer)}, a.at_ns)) e_.count_lost_by_model();
    }
    const std::int64_t now = clock.now_ns();
    if (line_.pop_due(now + 1, held_, flush)) {
      std::lock_guard<std::mutex> lock(m_);
      handle(held_.sample.st, held_.sample.trusted, held_.release_ns);
      continue;
    }
    if (flush || now >= until_ns) return;
    const std::int64_t next = std::min(line_.next_release().value_or(now + kPollNs), now + kPollNs);
    clock.sleep_until_ns(std::min(next, until_ns));
  }
}

}  // namespace doblab::runtime
