#include "core/runtime/monitor_engine.hpp"

#include <algorithm>
#include <cmath>

#include "core/rundir/run_output.hpp"
#include "core/base/version.hpp"

namespace doblab::runtime {

using nlohmann::json;

// ---------------- SampleJoin ----------------

SampleJoin::SampleJoin(std::int64_t patience, std::int64_t max_wait)
    : patience_(std::max<std::int64_t>(1, patience)), max_wait_(std::max<std::int64_t>(1, max_wait)) {}

void SampleJoin::plant(const TelemetryRecord& p) {
  const std::int64_t k = p.plant.k;
  if (k < next_ || plant_.count(k)) {
    ++plant_dup_;
    return;
  }
  ++plant_received_;
  plant_.emplace(k, p);
}

void SampleJoin::controller(const ControllerRecord& c) {
  if (c.k < next_) {  // its row has left (held values, or a resend of a k already joined)
    ++ctrl_late_;
    return;
  }
  if (ctrl_.count(c.k)) {
    ++ctrl_dup_;
    return;
  }
  ++ctrl_received_;
  ctrl_.emplace(c.k, c);
  ctrl_max_k_ = std::max(ctrl_max_k_, c.k);
}

bool SampleJoin::settled(std::int64_t k) const { return ctrl_.count(k) != 0 || ctrl_max_k_ > k; }

void SampleJoin::resume_after(const TrajectoryRow& last) {
  next_ = last.k + 1;
  held_ = ControllerOutput{last.q_ref, last.qdd_des, last.tau_dis_hat, last.current};
  have_held_ = true;
  for (auto it = plant_.begin(); it != plant_.end() && it->first < next_;) it = plant_.erase(it);
  for (auto it = ctrl_.begin(); it != ctrl_.end() && it->first < next_;) it = ctrl_.erase(it);
}

void SampleJoin::release(std::vector<JoinedSample>& out, bool final) {
  while (!plant_.empty()) {
    auto first = plant_.begin();
    if (first->first != next_) {
      // plant sample next_ is missing: a gap once enough later samples wait (or at the end)
      if (!final && static_cast<std::int64_t>(plant_.size()) < patience_) return;
      gaps_.emplace_back(next_, first->first - 1);
      for (auto it = ctrl_.begin(); it != ctrl_.end() && it->first < first->first;) {
        held_ = it->second.out;  // the controller's values at the last k before the gap's end
        have_held_ = true;
        it = ctrl_.erase(it);
      }
      next_ = first->first;
    }
    const std::int64_t k = next_;
    if (!final && !settled(k) && static_cast<std::int64_t>(plant_.size()) <= max_wait_) return;
    const TelemetryRecord& p = first->second;
    JoinedSample j;
    auto c = ctrl_.find(k);
    if (c != ctrl_.end()) {
      held_ = c->second.out;
      have_held_ = true;
      j.has_controller = true;
      j.compute_ns = c->second.compute_ns;
      j.controller_period_error_ns = c->second.period_error_ns;
      j.controller_flags = c->second.flags;
    }
    TrajectoryRow& r = j.row;
    r.k = k;
    r.t = p.plant.t;
    r.q = p.plant.q;
    r.qdot = p.plant.qdot;
    r.current_applied = p.plant.current_applied;
    r.tau_dis = p.plant.tau_dis;
    r.q_meas = p.plant.q_meas;
    r.v_meas = p.plant.v_meas;
    if (have_held_) {  // the last command computed at or before k (held, as the plant holds I[k])
      r.q_ref = held_.q_ref;
      r.current = held_.current;
      r.tau_dis_hat = held_.tau_hat;
      r.qdd_des = held_.qdd_des;
    }
    j.command_latency_ns = p.command_latency_ns;
    j.plant_period_error_ns = p.period_error_ns;
    j.plant_flags = p.flags;
    out.push_back(j);
    plant_.erase(first);
    for (auto it = ctrl_.begin(); it != ctrl_.end() && it->first <= k;) it = ctrl_.erase(it);
    next_ = k + 1;
  }
}

// ---------------- MonitorEngine ----------------

std::string event_key(const std::string& source, const std::string& kind, std::int64_t k, std::int64_t stamp_ns,
                      const std::string& detail_dump) {
  return source + '\x1f' + kind + '\x1f' + std::to_string(k) + '\x1f' + std::to_string(stamp_ns) + '\x1f' +
         detail_dump;
}

namespace {
std::int64_t batch_patience(const Scenario& s) { return 4 * std::max(1, s.network.telemetry_batch); }
std::int64_t wait_bound(const Scenario& s) {
  // 1 s of samples (a controller that never comes back), at least 4 batches
  const auto one_second = static_cast<std::int64_t>(std::ceil(1.0 / s.sample_time));
  return std::max(one_second, batch_patience(s));
}
}  // namespace

MonitorEngine::MonitorEngine(const Scenario& s, std::string run_id, std::string digest, RowSink& sink, std::uint32_t axis)
    : s_(s), run_id_(std::move(run_id)), digest_(std::move(digest)), sink_(sink), axis_(axis), join_(batch_patience(s), wait_bound(s)), metrics_(s) {}

// One batch of records: trusted sender, right axis, every k inside [0, samples); the rest is
// counted by reason and never joined.
template <class Record, class K, class Add>
void MonitorEngine::admit(std::uint32_t axis, const std::vector<Record>& batch, bool trusted, K k_of, Add add) {
  if (!trusted) {
    ++foreign_;
    return;
  }
  if (axis != axis_) {
    reject("axis");
    return;
  }
  const std::int64_t n = s_.samples();
  for (const auto& r : batch) {
    const std::int64_t k = k_of(r);
    if (k < 0 || k >= n) {
      reject("horizon");
      continue;
    }
    add(r);
  }
}

void MonitorEngine::telemetry(std::uint32_t axis, const std::vector<TelemetryRecord>& batch, bool trusted) {
  admit(axis, batch, trusted, [](const TelemetryRecord& p) { return p.plant.k; },
        [this](const TelemetryRecord& p) { join_.plant(p); });
}

void MonitorEngine::controller_status(std::uint32_t axis, const std::vector<ControllerRecord>& batch, bool trusted) {
  admit(axis, batch, trusted, [](const ControllerRecord& c) { return c.k; },
        [this](const ControllerRecord& c) { join_.controller(c); });
}

bool MonitorEngine::event(const EventRecord& e, const std::string& writer_role) {
  if (writer_role.empty() || e.source != writer_role) {
    ++foreign_;  // a stranger, or a session member speaking for another one
    return false;
  }
  json detail = json::parse(e.detail, nullptr, false);
  if (detail.is_discarded()) detail = json(e.detail);
  const std::string key = event_key(e.source, e.kind, e.k, e.stamp_ns, detail.dump());
  if (!seen_events_.insert(key).second) {
    ++events_duplicate_;
    return false;
  }
  json line{{"k", e.k}, {"stamp_ns", e.stamp_ns}, {"source", e.source}, {"kind", e.kind}, {"detail", detail}};
  if (e.kind == "end" && e.source == "plant") plant_end_ = detail;
  if (e.kind == "end" && e.source == "controller") controller_end_ = detail;
  if (e.kind == "watchdog_trip") ++watchdog_trips_;
  sink_.event(line);
  return true;
}

void MonitorEngine::account(const JoinedSample& j) {
  metrics_.add(j.row);
  misses_ += (j.plant_flags & kFlagDeadlineMiss) != 0;
  miss_watch_.add((j.plant_flags & kFlagDeadlineMiss) != 0);
  if (j.command_latency_ns >= 0) latency_us_.add(static_cast<double>(j.command_latency_ns) / 1e3);
  period_err_us_.add(static_cast<double>(j.plant_period_error_ns) / 1e3);
  if (j.has_controller) {
    ctrl_period_err_us_.add(static_cast<double>(j.controller_period_error_ns) / 1e3);
    compute_us_.add(static_cast<double>(j.compute_ns) / 1e3);
  }
}

void MonitorEngine::poll(bool final) {
  ready_.clear();
  join_.release(ready_, final);
  for (const auto& j : ready_) {
    account(j);
    sink_.row(j);
  }
}

void MonitorEngine::restore_timing(const TimingRow& t) {
  misses_ += t.deadline_miss;
  if (t.command_latency_us >= 0.0) latency_us_.add(t.command_latency_us);
  period_err_us_.add(t.plant_period_error_us);
  if (t.has_controller) {
    ctrl_period_err_us_.add(t.controller_period_error_us);
    compute_us_.add(t.compute_us);
  }
}

void MonitorEngine::restore_event(const json& line) {
  const std::string source = line.value("source", ""), kind = line.value("kind", "");
  const json detail = line.contains("detail") ? line["detail"] : json(nullptr);
  seen_events_.insert(
      event_key(source, kind, line.value("k", std::int64_t{0}), line.value("stamp_ns", std::int64_t{0}), detail.dump()));
  if (kind == "end" && source == "plant") plant_end_ = detail;
  if (kind == "end" && source == "controller") controller_end_ = detail;
  if (kind == "watchdog_trip") ++watchdog_trips_;
}

std::int64_t MonitorEngine::expected_samples() const {
  if (plant_end_.is_object()) return plant_end_.value("samples", s_.samples());
  return s_.samples();
}

bool MonitorEngine::done() const {
  if (!plant_ended()) return false;
  std::int64_t gap = 0;
  for (const auto& [a, b] : join_.gaps()) gap += b - a + 1;
  return rows_written() + gap >= expected_samples() && join_.waiting() == 0;
}

std::int64_t MonitorEngine::rejected(const std::string& reason) const {
  auto it = rejected_.find(reason);
  return it == rejected_.end() ? 0 : it->second;
}

json MonitorEngine::missing() const {
  json m = json::array();
  if (!plant_end_.is_object()) m.push_back("plant end record (the plant did not finish)");
  if (!controller_end_.is_object()) m.push_back("controller end record (the controller did not finish)");
  const std::int64_t expected = expected_samples();
  const std::int64_t have = rows_written();
  if (have < expected) {
    std::string ranges;
    const auto add = [&ranges](std::int64_t a, std::int64_t b) {
      if (!ranges.empty()) ranges += ", ";
      ranges += std::to_string(a);
      if (b != a) {
        ranges += '-';
        ranges += std::to_string(b);
      }
    };
    int shown = 0;
    for (const auto& [a, b] : join_.gaps()) {
      if (shown++ == 8) {
        ranges += ", …";
        break;
      }
      add(a, b);
    }
    const std::int64_t last = metrics_.last().k;  // −1 before the first row
    if (last + 1 < expected && shown <= 8) add(last + 1, expected - 1);
    m.push_back("trajectory: " + std::to_string(expected - have) + " of " + std::to_string(expected) +
                " samples (k " + ranges + ")");
  }
  return m;
}

// Realtime: the latency of every command the plant applied, on time or late, from the plant's
// end record; the on-time-only figure (censored: late commands left out) only beside it,
// labelled; the late fraction. Without the plant's end record (a killed plant) the figure is
// timing.csv's, one command per sample, and says so.
void MonitorEngine::add_command_latency(json& timing) const {
  if (s_.mode != TimingMode::realtime) return;
  if (plant_end_.is_object() && plant_end_.contains("command_latency_us")) {
    timing["command_latency_us"] = plant_end_["command_latency_us"];
    timing["command_latency_on_time_us"] = plant_end_.value("command_latency_on_time_us", json(nullptr));
    timing["commands_late"] = plant_end_.value("commands_late", std::int64_t{0});
    timing["late_fraction"] = plant_end_.value("late_fraction", 0.0);
    timing["command_latency_source"] =
        "every command the plant applied, on time or late (the plant's end record); "
        "command_latency_on_time_us: only those applied in the interval they were due (censored)";
  } else {
    timing["command_latency_source"] =
        "timing.csv: one command per sample (the due one, else the late one); the plant's end record is missing";
  }
}

json MonitorEngine::summary() const {
  const bool diverged = plant_end_.is_object() && plant_end_.value("diverged", false);
  std::optional<double> t_div;
  if (diverged && plant_end_["t_diverge"].is_number()) t_div = plant_end_["t_diverge"].get<double>();
  json j = summary_json(metrics_.summary(diverged, t_div));
  const auto pct = [](const Percentiles& p) { return percentiles_json(p); };
  const std::int64_t published =
      plant_end_.is_object() ? plant_end_.value("telemetry_published", std::int64_t{-1}) : -1;
  const std::int64_t rejected =
      (plant_end_.is_object() ? plant_end_.value("rejected_commands", std::int64_t{0}) : 0) +
      (controller_end_.is_object() ? controller_end_.value("rejected_states", std::int64_t{0}) : 0);
  const auto n = static_cast<double>(rows_written());
  j["command"] = "run";
  j["mode"] = to_string(s_.mode);
  j["scenario"] = scenario_json(s_);
  j["timing"] = json{
      {"command_latency_us", pct(latency_us_.result())},
      {"plant_period_error_us", pct(period_err_us_.result())},
      {"controller_period_error_us", pct(ctrl_period_err_us_.result())},
      {"controller_compute_us", pct(compute_us_.result())},
      {"deadline_misses", misses_},
      {"deadline_miss_pct", rows_written() == 0 ? 0.0 : 100.0 * static_cast<double>(misses_) / n},
      {"rejected_samples", rejected},
      {"watchdog_trips", plant_end_.is_object() ? plant_end_.value("watchdog_trips", watchdog_trips_) : watchdog_trips_},
      {"samples_published", published},
      {"samples_received", join_.plant_received() + restored_rows_},
      {"controller_samples_received", join_.controller_received()}};
  add_command_latency(j["timing"]);
  j["record"] = json{{"rows", rows_written()},
                     {"resumed_after_rows", restored_rows_},
                     {"plant_duplicates", join_.plant_duplicates()},
                     {"controller_duplicates", join_.controller_duplicates()},
                     {"controller_late", join_.controller_late()},
                     {"events_duplicate", events_duplicate_},
                     {"rejected_by_reason", rejected_},
                     {"gaps", join_.gaps().size()}};
  j["plant"] = plant_end_;
  j["controller"] = controller_end_;
  j["run_id"] = run_id_;
  j["scenario_digest"] = digest_;
  j["version"] = version();
  j["foreign_samples"] = foreign_;
  j.update(determinism(s_.mode, plant_end_));
  const json m = missing();
  j["complete"] = m.empty();
  j["missing"] = m;
  return j;
}

}  // namespace doblab::runtime
