#include "core/runtime/monitor_driver.hpp"

#include <cstdio>

namespace doblab::runtime {

int MonitorDriver::run() {
  Clock& clock = p_.clock;
  const std::int64_t start = clock.now_ns();
  std::int64_t next_status = start, end_seen = -1, stop_at = -1, progress_at = start;
  std::int64_t last_rows = -1;
  while (true) {
    p_.telemetry.wait(kPassNs);
    drain();
    e_.poll();
    p_.ticks.pass();
    const std::int64_t now = clock.now_ns();
    if (now >= next_status) {
      print_status();
      p_.ticks.status_tick();
      next_status = now + kStatusNs;
    }
    if (e_.rows_written() != last_rows) last_rows = e_.rows_written(), progress_at = now;
    if (e_.plant_ended() && end_seen < 0) end_seen = now;
    if (e_.done() && e_.controller_ended()) break;
    if (end_seen >= 0 && now - end_seen > kStragglersNs) break;
    if (clock.stop_requested()) {  // Ctrl-C: a short wait for the plant's final record
      if (stop_at < 0) stop_at = now + kStopGraceNs;
      if (e_.plant_ended() || now > stop_at) break;
    }
    if (end_seen < 0 && now - progress_at > kSilenceNs) {
      p_.log << "\ndoblab-monitor: no telemetry for 30 s and no end of run: giving up\n";
      return 1;
    }
  }
  p_.log << "\n";
  return e_.plant_ended() ? 0 : 1;
}

// Records only from the session's plant and controller (the engine counts the rest as foreign).
void MonitorDriver::drain() {
  while (p_.telemetry.take(telemetry_)) {
    e_.telemetry(telemetry_.sample.axis, telemetry_.sample.records, p_.plants.trusted(telemetry_.writer));
  }
  while (p_.status.take(status_)) {
    e_.controller_status(status_.sample.axis, status_.sample.records, p_.controllers.trusted(status_.writer));
  }
  while (p_.events.take(event_)) {
    const EventRecord& e = event_.sample;
    const char* role = p_.plants.trusted(event_.writer)        ? "plant"
                       : p_.controllers.trusted(event_.writer) ? "controller"
                       : p_.launchers.trusted(event_.writer)   ? "launcher"
                                                               : "";
    if (e_.event(e, role) && e.kind != "end" && e.kind != "mode") {
      p_.log << "\ndoblab-monitor: event " << e.source << "/" << e.kind << " at k=" << e.k << ": " << e.detail << "\n";
    }
  }
}

void MonitorDriver::print_status() {
  if (const auto w = e_.take_feasibility_warning()) p_.log << "\ndoblab-monitor: warning: " << *w << "\n";
  const TrajectoryRow& r = e_.last_row();
  if (r.k < 0 || r.k == last_status_k_) return;
  last_status_k_ = r.k;
  char line[200];
  std::snprintf(line, sizeof line, "\r[monitor] t=%.3f s  k=%lld  q=%+.5f rad  I=%+.4g A  misses=%lld   ", r.t,
                static_cast<long long>(r.k), r.q, r.current_applied, static_cast<long long>(e_.deadline_misses()));
  p_.log << line << std::flush;
}

}  // namespace doblab::runtime
