#include "core/runtime/plant_engine.hpp"

#include <algorithm>
#include <cmath>

namespace doblab::runtime {

using nlohmann::json;

PlantEngine::PlantEngine(const Scenario& s, EventSink& events, bool simulated_time, std::uint32_t axis)
    : s_(s),
      events_(events),
      loop_(s),
      watchdog_(s.plant.watchdog_samples),
      horizon_(s.samples()),
      loop_delay_whole_(static_cast<std::int64_t>(
          std::floor(s.network.state_delay.nominal_samples() + s.network.command_delay.nominal_samples()))),
      simulated_time_(simulated_time),
      axis_(axis) {
  for (const Fault& f : s.faults.faults) {
    if (is_window(f.kind)) {
      fault_marks_.push_back({f.k_from, f.index, "fault_start"});
      if (f.k_to < s.samples()) fault_marks_.push_back({f.k_to, f.index, "fault_end"});
    } else {
      fault_marks_.push_back({f.k_from, f.index, "fault"});
    }
  }
  std::stable_sort(fault_marks_.begin(), fault_marks_.end(),
                   [](const FaultMark& a, const FaultMark& b) { return a.k < b.k; });
}

void PlantEngine::announce_faults() {
  for (; mark_cursor_ < fault_marks_.size() && fault_marks_[mark_cursor_].k <= loop_.k(); ++mark_cursor_) {
    const FaultMark& m = fault_marks_[mark_cursor_];
    const Fault& f = s_.faults.faults[m.fault];
    events_.event(m.event, m.k, json{{"fault", f.index}, {"kind", to_string(f.kind)}, {"t", loop_.t()}}.dump());
  }
}

PlantEngine::Sample PlantEngine::begin_sample() {
  Sample out;
  announce_faults();
  out.m = loop_.sample();
  rec_ = TelemetryRecord{};
  rec_.plant = loop_.record();
  applied_ = false;
  if (loop_.diverged()) {
    out.publish = false;
    return out;
  }
  if (simulated_time_) {
    const SampleFate f = loop_.fate();
    out.publish = f.state_delivered && f.answered;
    out.state_delivered = f.state_delivered;
  }
  if (out.publish) ++stats_.states_published;
  return out;
}

void PlantEngine::reject(Rejection r, std::int64_t k) {
  stats_.rejected.add(r);
  if (stats_.rejected.total() <= 20) {
    events_.event("rejected", k, json{{"reason", to_string(r)}, {"topic", "doblab/command"}}.dump());
  }
}

Offer PlantEngine::offer(const CommandMsg& c, bool trusted, std::int64_t now_ns) {
  if (!trusted) {
    reject(Rejection::foreign, c.k);
    return Offer::rejected;
  }
  // Validation first; only a valid command may be recognised as a duplicate.
  const Rejection content = check_command(c.axis, axis_, c.k, c.current, -1, loop_.k(), horizon_);
  if (content != Rejection::none) {
    reject(content, c.k);
    return Offer::rejected;
  }
  if (const double* applied = answered_window_.find(c.k); applied && *applied == c.current) {
    ++stats_.duplicates;
    return Offer::duplicate;
  }
  if (c.k <= last_applied_k_) {
    reject(Rejection::stale, c.k);
    return Offer::rejected;
  }
  switch (loop_.command(c.k, c.current)) {
    case CommandOutcome::applied:
      ++stats_.commands_applied;
      last_applied_k_ = c.k;
      answered_window_.put(c.k, c.current);
      applied_ = true;
      if (c.k == loop_.k()) rec_.command_latency_ns = now_ns - c.state_stamp_ns;
      return Offer::applied;
    case CommandOutcome::lost_by_model:
      ++stats_.commands_lost_by_model;
      answered_window_.put(c.k, c.current);  // its resent answer is a duplicate, not a stranger
      return Offer::lost_by_model;
    case CommandOutcome::unexpected:
      reject(Rejection::stale, c.k);
      return Offer::rejected;
  }
  return Offer::ignored;
}

void PlantEngine::peer_lost() {
  if (!loop_.awaited_command()) return;
  loop_.abandon_awaited();
  ++stats_.given_up;
  ++stats_.deadline_misses;
  rec_.flags |= kFlagDeadlineMiss | kFlagPeerLost;
  wall_clock_decision("the controller was lost (DDS) at k " + std::to_string(loop_.k()) +
                      ": awaited commands were given up on wall-clock time");
}

void PlantEngine::wall_clock_decision(const std::string& reason) {
  if (deterministic_) nondeterministic_reason_ = reason;
  deterministic_ = false;
}

void PlantEngine::close_interval(bool valid) {
  gap_ = valid ? 0 : gap_ + 1;
  if (gap_ > stats_.longest_gap) {
    stats_.longest_gap = gap_;
    stats_.longest_gap_from = loop_.k() - gap_ + 1;
  }
  switch (watchdog_.update(valid)) {
    case Watchdog::Change::tripped:
      loop_.safe_state();
      events_.event("watchdog_trip", loop_.k(),
                    json{{"missing_samples", watchdog_.missing()}, {"t", loop_.t()}}.dump());
      break;
    case Watchdog::Change::recovered:
      events_.event("watchdog_recover", loop_.k(), json{{"t", loop_.t()}}.dump());
      break;
    case Watchdog::Change::none: break;
  }
  if (watchdog_.tripped()) rec_.flags |= kFlagWatchdog;
}

const TelemetryRecord& PlantEngine::end_interval() {
  // Lockstep answers every state within its own sample, so every interval counts for the
  // watchdog: a lost state or command, a crashed or frozen controller, a lost peer all leave it
  // without a valid command (docs/design.md §3: "no valid command for N samples").
  close_interval(applied_);
  return rec_;
}

const TelemetryRecord& PlantEngine::apply_realtime(std::vector<Arrival>& pending, std::int64_t start_ns,
                                                   std::int64_t end_ns, std::int64_t period_ns) {
  const std::int64_t interval = loop_.k();
  std::sort(pending.begin(), pending.end(),
            [](const Arrival& a, const Arrival& b) { return a.effective_ns < b.effective_ns; });
  std::size_t used = 0;
  bool due_applied = false;
  for (; used < pending.size() && pending[used].effective_ns < end_ns; ++used) {
    const Arrival& a = pending[used];
    const CommandMsg& c = a.command;
    if (!a.trusted) {
      reject(Rejection::foreign, c.k);
      continue;
    }
    const Rejection r = check_command(c.axis, axis_, c.k, c.current, last_applied_k_, interval, horizon_);
    if (r != Rejection::none) {
      reject(r, c.k);
      continue;
    }
    const std::int64_t due = c.k + loop_delay_whole_;  // the interval this command is due in
    applied_ = true;                                      // a valid command: the controller is alive
    if (due < interval) {
      ++stats_.commands_late;
      if (s_.realtime.late_policy == LatePolicy::hold_previous) {
        ++stats_.late_discarded;
        last_applied_k_ = c.k;
        continue;
      }
      rec_.flags |= kFlagLate;
    }
    const double fraction = std::clamp(static_cast<double>(a.effective_ns - start_ns) / static_cast<double>(period_ns),
                                       0.0, 0.999999);
    loop_.command_now(c.k, c.current, fraction);
    last_applied_k_ = c.k;
    ++stats_.commands_applied;
    const std::int64_t latency_ns = a.effective_ns - c.state_stamp_ns;
    applied_latency_us_.add(static_cast<double>(latency_ns) / 1e3);
    if (due >= interval) {
      due_applied = true;
      on_time_latency_us_.add(static_cast<double>(latency_ns) / 1e3);
    }
    if (due >= interval || !due_applied) rec_.command_latency_ns = latency_ns;  // the due one, else the late one
  }
  pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(used));
  // A command was due in this interval if its state existed: k − ⌊δ⌋ ≥ 0.
  const bool due_now = interval - loop_delay_whole_ >= 0;
  if (due_now && !due_applied) {
    ++stats_.deadline_misses;
    rec_.flags |= kFlagDeadlineMiss;
  }
  if (due_now || applied_) close_interval(applied_);
  return rec_;
}

json determinism(TimingMode mode, const json& plant_end) {
  json reason = nullptr;
  if (mode != TimingMode::lockstep) {
    reason = "realtime: the network's timing enters the physics";
  } else if (!plant_end.is_object()) {
    reason = "no plant end record";
  } else if (!plant_end.value("deterministic", false)) {
    reason = plant_end.value("nondeterministic_reason", std::string("the plant's end record says so"));
  }
  return json{{"deterministic", reason.is_null()}, {"nondeterministic_reason", reason}};
}

json PlantEngine::end_record() const {
  json reasons = json::object();
  for (std::size_t i = 1; i < stats_.rejected.by_reason.size(); ++i) {
    reasons[to_string(static_cast<Rejection>(i))] = stats_.rejected.by_reason[i];
  }
  json j{{"diverged", loop_.diverged()},
          {"t_diverge", loop_.diverged() ? json(loop_.t()) : json(nullptr)},
          {"deterministic", deterministic_},
          {"nondeterministic_reason", deterministic_ ? json(nullptr) : json(nondeterministic_reason_)},
          {"states_published", stats_.states_published},
          {"commands_applied", stats_.commands_applied},
          {"commands_lost_by_model", stats_.commands_lost_by_model},
          {"deadline_misses", stats_.deadline_misses},
          {"commands_late", stats_.commands_late},
          {"late_discarded", stats_.late_discarded},
          {"duplicate_commands", stats_.duplicates},
          {"commands_given_up", stats_.given_up},
          {"overruns", stats_.overruns},
          {"longest_command_gap", {{"samples", stats_.longest_gap},
                                   {"from_k", stats_.longest_gap_from},
                                   {"seconds", static_cast<double>(stats_.longest_gap) * s_.sample_time}}},
          {"watchdog_trips", watchdog_.trips()},
          {"watchdog_recoveries", watchdog_.recoveries()},
          {"rejected_commands", stats_.rejected.total()},
          {"rejected_by_reason", reasons},
          {"stale_dropped", loop_.stale_commands()}};
  if (!simulated_time_) {  // realtime: the latency of every applied command, and how many were late
    const std::int64_t valid = stats_.commands_applied + stats_.late_discarded;
    j["command_latency_us"] = percentiles_json(applied_latency_us_.result());
    j["command_latency_on_time_us"] = percentiles_json(on_time_latency_us_.result());
    j["late_fraction"] = valid == 0 ? 0.0 : static_cast<double>(stats_.commands_late) / static_cast<double>(valid);
  }
  return j;
}

}  // namespace doblab::runtime
