#include "core/runtime/robot_monitor.hpp"

#include <algorithm>

#include "core/analysis/workspace.hpp"
#include "core/base/version.hpp"
#include "core/rundir/envelope_growth.hpp"

namespace doblab::runtime {

RobotMonitor::RobotMonitor(const Scenario& s, const std::string& run_id, const std::string& digest, RunRecord& record,
                           LiveRow live, LiveEvent live_event)
    : s_(s),
      run_id_(run_id),
      digest_(digest),
      record_(record),
      live_(std::move(live)),
      live_event_(std::move(live_event)),
      queues_(s.axes.size()) {
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    models_.push_back(
        std::make_unique<Scenario>(analysis::decoupled_joint(s, i, analysis::joint_range(s, i).inertia_initial)));
    sinks_.push_back(std::make_unique<AxisQueue>(queues_[i], record_, live_event_));
    engines_.push_back(
        std::make_unique<MonitorEngine>(*models_[i], run_id, digest, *sinks_[i], static_cast<std::uint32_t>(i)));
  }
}

void RobotMonitor::telemetry(std::uint32_t axis, const std::vector<TelemetryRecord>& batch, bool trusted) {
  engine_of(axis).telemetry(axis, batch, trusted);
}

void RobotMonitor::controller_status(std::uint32_t axis, const std::vector<ControllerRecord>& batch, bool trusted) {
  engine_of(axis).controller_status(axis, batch, trusted);
}

bool RobotMonitor::event(const EventRecord& e, const std::string& writer_role) {
  return engine_of(e.axis).event(e, writer_role);
}

void RobotMonitor::poll(bool final) {
  for (auto& e : engines_) e->poll(final);
  release(final);
}

// Row k of every joint that has it, once no joint can still bring a row k (each queue holds a
// row at or past k; final: whatever is queued), in axis order.
void RobotMonitor::release(bool final) {
  while (true) {
    std::int64_t k = -1;
    bool all = true;
    for (const auto& q : queues_) {
      if (q.empty()) {
        all = false;
        continue;
      }
      k = k < 0 ? q.front().row.k : std::min(k, q.front().row.k);
    }
    if (k < 0 || (!all && !final)) return;
    for (std::size_t i = 0; i < queues_.size(); ++i) {
      if (queues_[i].empty() || queues_[i].front().row.k != k) continue;
      record_.row_of(i, queues_[i].front());
      if (live_) live_(i, queues_[i].front());
      queues_[i].pop_front();
      ++rows_;
    }
  }
}

bool RobotMonitor::plant_ended() const {
  return std::all_of(engines_.begin(), engines_.end(), [](const auto& e) { return e->plant_ended(); });
}

bool RobotMonitor::controller_ended() const {
  return std::all_of(engines_.begin(), engines_.end(), [](const auto& e) { return e->controller_ended(); });
}

bool RobotMonitor::done() const {
  return std::all_of(engines_.begin(), engines_.end(), [](const auto& e) { return e->done(); }) &&
         std::all_of(queues_.begin(), queues_.end(), [](const auto& q) { return q.empty(); });
}

std::int64_t RobotMonitor::deadline_misses() const {
  std::int64_t n = 0;
  for (const auto& e : engines_) n += e->deadline_misses();
  return n;
}

std::optional<std::string> RobotMonitor::take_feasibility_warning() {
  for (std::size_t i = 0; i < engines_.size(); ++i) {
    if (auto w = engines_[i]->take_feasibility_warning()) return "axis " + std::to_string(i) + ": " + *w;
  }
  return std::nullopt;
}

// The robot's summary.json: the run's verdicts (complete, deterministic, diverged, the worst
// joint's classification) over every joint's own summary in axes[i].
nlohmann::json RobotMonitor::summary() const {
  nlohmann::json axes = nlohmann::json::array(), missing = nlohmann::json::array();
  bool complete = true, deterministic = true, diverged = false;
  nlohmann::json reason;
  std::size_t worst = 0;
  for (std::size_t i = 0; i < engines_.size(); ++i) {
    nlohmann::json a = engines_[i]->summary();
    a["axis"] = i;
    complete = complete && a.value("complete", false);
    for (const auto& m : a["missing"]) missing.push_back({{"axis", i}, {"missing", m}});
    if (!a.value("deterministic", false)) {
      if (deterministic) reason = a["nondeterministic_reason"];
      deterministic = false;
    }
    diverged = diverged || a.value("diverged", false);
    const auto cls = [&](std::size_t j) { return axes[j]["observed"].value("classification", std::string("unknown")); };
    axes.push_back(std::move(a));
    if (class_rank(cls(i)) > class_rank(cls(worst))) worst = i;
  }
  return {{"command", "run"},
          {"mode", to_string(s_.mode)},
          {"robot", to_string(s_.robot->model)},
          {"scenario", {{"name", s_.name}, {"mode", to_string(s_.mode)}, {"sample_time", s_.sample_time},
                        {"duration", s_.duration}, {"robot", to_string(s_.robot->model)}, {"axes", s_.axes.size()}}},
          {"samples", axes[0].value("samples", std::int64_t{0})},
          {"diverged", diverged},
          {"observed", {{"classification", axes[worst]["observed"].value("classification", std::string("unknown"))},
                        {"axis", worst}}},
          {"axes", axes},
          {"record", {{"rows", rows_}}},
          {"run_id", run_id_},
          {"scenario_digest", digest_},
          {"version", version()},
          {"deterministic", deterministic},
          {"nondeterministic_reason", reason},
          {"complete", complete},
          {"missing", missing}};
}

}  // namespace doblab::runtime
