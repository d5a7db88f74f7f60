#include "core/runtime/plant_realtime_driver.hpp"

#include <cmath>

namespace doblab::runtime {

PlantRealtimeDriver::PlantRealtimeDriver(const Scenario& s, PlantEngine& e, PlantPorts& p,
                                         BatchInbox<CommandMsg>& commands)
    : e_(e),
      p_(p),
      commands_(commands),
      watch_(e, p),
      ts_ns_(std::llround(s.sample_time * 1e9)),
      spin_ns_(std::llround(s.realtime.spin_us * 1e3)),
      line_(s, FaultPath::command) {
  pending_.reserve(256);
  batch_.reserve(kBatch);
}

int PlantRealtimeDriver::run() {
  Clock& clock = p_.clock;
  const std::int64_t t0 = clock.now_ns() + kStartDelayNs;
  std::int64_t last_deadline = t0;
  bool have_record = false;
  for (std::int64_t j = 0; !clock.stop_requested(); ++j) {
    const std::int64_t deadline = t0 + j * ts_ns_;
    const std::int64_t wake = clock.wake_at(deadline, spin_ns_);
    if (wake - deadline > ts_ns_) e_.count_overrun();
    if (j > 0) {
      // Interval j−1 = [deadline_{j−1}, deadline_j): the commands effective in it.
      admit_arrivals();
      while (line_.pop_due(deadline, due_)) {
        due_.sample.effective_ns = due_.release_ns;
        pending_.push_back(due_.sample);
      }
      last_record_ = e_.apply_realtime(pending_, last_deadline, deadline, ts_ns_);
      have_record = true;
      e_.advance();
      if (e_.finished()) break;
    }
    last_deadline = deadline;
    const PlantEngine::Sample smp = e_.begin_sample();
    if (!e_.diverged()) p_.states.publish({kAxis, e_.k(), e_.t(), smp.m.q, smp.m.v, deadline});
    // Bookkeeping of sample j−1 only after state j is out: it never delays the loop.
    if (have_record) p_.telemetry.push(last_record_);
    have_record = false;
    e_.set_period_error(wake - deadline);
    watch_.alive();
    p_.progress.set_k(e_.k());
    if (e_.diverged()) {
      p_.telemetry.push(e_.end_interval());
      break;
    }
  }
  if (have_record) p_.telemetry.push(last_record_);
  return clock.stop_requested() ? 130 : 0;
}

// The arrivals since the last period enter the delay line (the link model may lose them).
void PlantRealtimeDriver::admit_arrivals() {
  commands_.take_all(batch_);
  for (const Arrival<CommandMsg>& a : batch_) {
    const bool trusted = p_.controllers.trusted(a.writer);
    if (line_.admit(a.sample.k, {a.sample, trusted, 0}, a.at_ns) && trusted) watch_.applied_from(a.writer);
  }
}

}  // namespace doblab::runtime
