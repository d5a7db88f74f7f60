// doblab-monitor: subscriber-only monitor (DESIGN.md §3, §6). It only ever receives, so it cannot
// slow the loop. Records the run directory: trajectory.csv (the same columns as `simulate`),
// timing.csv, events.jsonl and summary.json with the timing figures; prints a live one-line status
// about twice a second.
#include <filesystem>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/metrics.hpp"
#include "core/run_output.hpp"
#include "core/run_identity.hpp"
#include "core/version.hpp"
#include "dashboard/live_dashboard.hpp"
#include "transport/node_main.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"

using namespace doblab;
using namespace doblab::transport;
using nlohmann::json;

namespace {


std::uint64_t session_run_id(const NodeOptions& o, const Scenario& s) {
  if (o.run_id) return *o.run_id;
  return find_run_id(s, std::chrono::milliseconds(static_cast<long>(o.match_timeout * 1000)), "doblab-monitor");
}

class MonitorNode {
 public:
  MonitorNode(const NodeOptions& o, const Scenario& s)
      : opt_(o),
        s_(s),
        dir_(o.out.value_or(s.output_dir + "/" + s.name + "-run")),
        id_(SessionIdentity::of(s, session_run_id(o, s))),
        dds_(s.network.domain, s.network.profile, "doblab-monitor", runtime::encode_tag(id_.tag("monitor")),
             id_.partition(), credentials(s.network.security, "monitor")),
        telemetry_r_(dds_, kTelemetryTopic, record_reader_qos()),
        status_r_(dds_, kControllerStatusTopic, record_reader_qos()),
        event_r_(dds_, kEventTopic, event_reader_qos()),
        plants_(dds_, "plant", id_.run_id, id_.digest),
        controllers_(dds_, "controller", id_.run_id, id_.digest) {}

  int run() {
    if (opt_.http) {  // the live page: its own threads; drain() only pushes into its lock-free feed
      try {
        dash_ = std::make_unique<dashboard::LiveDashboard>(
            *opt_.http, s_, json{{"dir", dir_}, {"run_id", runtime::run_id_text(id_.run_id)}});
      } catch (const std::exception& e) {
        std::cerr << "doblab-monitor: --http " << *opt_.http << ": " << e.what() << "\n";
        return 2;
      }
      std::cerr << "doblab-monitor: dashboard at " << dash_->url() << "\n";
    }
    const int rc = record();
    if (dash_) dash_->finish(1.0);  // the end of the run reaches the pages before the server stops
    return rc;
  }

 private:
  int record() {
    std::filesystem::create_directories(dir_);
    events_.open(dir_ + "/events.jsonl");
    const auto t = std::chrono::milliseconds(static_cast<long>(opt_.match_timeout * 1000));
    join_session(dds_, id_, t, "doblab-monitor");
    write_run_identity(dir_, s_, runtime::run_id_text(id_.run_id), id_.digest);
    if (!telemetry_r_.wait_for_match(1, t) || !status_r_.wait_for_match(1, t) || !event_r_.wait_for_match(2, t)) {
      std::cerr << "doblab-monitor: the plant and controller did not appear within " << opt_.match_timeout
                << " s (domain " << s_.network.domain << ")\n";
      return 3;
    }
    std::int64_t next_status = monotonic_ns();
    std::int64_t deadline = -1;  // after the plant's end: wait for stragglers until then
    std::int64_t silent_since = monotonic_ns();
    std::size_t last_count = 0;
    std::int64_t stop_grace_until = -1;  // on Ctrl-C: a short wait for the plant's final record
    while (true) {
      telemetry_r_.wait(std::chrono::milliseconds(20));
      drain();
      const std::int64_t now = monotonic_ns();
      if (stop_requested()) {
        if (stop_grace_until < 0) stop_grace_until = now + 2'000'000'000LL;
        if (plant_end_.is_object() || now > stop_grace_until) break;
      }
      if (now >= next_status) {
        print_status();
        next_status = now + 500'000'000;
      }
      if (plant_end_.is_object() && deadline < 0) deadline = now + 5'000'000'000LL;
      if (plant_end_.is_object()) {
        const auto expected = plant_end_.value("samples", std::int64_t{0});
        const bool all = static_cast<std::int64_t>(plant_.size()) >= expected;
        if ((all && controller_end_.is_object()) || now > deadline) break;
      }
      if (plant_.size() != last_count) {
        last_count = plant_.size();
        silent_since = now;
      } else if (!plant_end_.is_object() && now - silent_since > 30'000'000'000LL) {
        std::cerr << "\ndoblab-monitor: no telemetry for 30 s and no end of run: giving up\n";
        write_outputs();
        return 1;
      }
    }
    std::cerr << "\n";
    write_outputs();
    return plant_end_.is_object() ? 0 : 1;
  }

  // Records only from the session's plant and controller; anything else is counted as foreign.
  void drain() {
    eprosima::fastdds::dds::SampleInfo info;
    msg::Telemetry tm;
    while (telemetry_r_.take(tm, info)) {
      if (!plants_.trusted(info)) {
        ++foreign_;
        continue;
      }
      for (const auto& p : tm.samples()) plant_[p.k()] = p;
      if (dash_) {
        for (const auto& p : tm.samples()) {
          dash_->feed().push_plant({p.k(), p.t(), p.q(), p.current_applied(), p.tau_dis(),
                                    p.command_latency_ns() >= 0 ? p.command_latency_ns() / 1e3 : -1.0, p.flags()});
        }
      }
    }
    msg::ControllerStatus cs;
    while (status_r_.take(cs, info)) {
      if (!controllers_.trusted(info)) {
        ++foreign_;
        continue;
      }
      for (const auto& c : cs.samples()) controller_[c.k()] = c;
      if (dash_) {
        for (const auto& c : cs.samples()) dash_->feed().push_controller({c.k(), c.q_ref(), c.current(), c.tau_hat(), c.flags()});
      }
    }
    msg::Event e;
    while (event_r_.take(e, info)) {
      const bool from_plant = plants_.trusted(info), from_controller = controllers_.trusted(info);
      if (!from_plant && !from_controller) {
        ++foreign_;
        continue;
      }
      if ((e.source() == "plant" && !from_plant) || (e.source() == "controller" && !from_controller)) {
        ++foreign_;
        continue;
      }
      json j{{"k", e.k()}, {"stamp_ns", e.stamp_ns()}, {"source", e.source()}, {"kind", e.kind()}};
      json detail = json::parse(e.detail(), nullptr, false);
      j["detail"] = detail.is_discarded() ? json(e.detail()) : detail;
      events_ << j.dump() << "\n";
      if (dash_) dash_->feed().push_event({e.k(), e.source(), e.kind(), e.detail()});
      events_.flush();
      if (e.kind() == "end" && e.source() == "plant") plant_end_ = j["detail"];
      if (e.kind() == "end" && e.source() == "controller") controller_end_ = j["detail"];
      if (e.kind() == "watchdog_trip") ++watchdog_trips_;
      if (e.kind() != "end" && e.kind() != "mode") {
        std::cerr << "\ndoblab-monitor: event " << e.source() << "/" << e.kind() << " at k=" << e.k() << ": "
                  << e.detail() << "\n";
      }
    }
  }

  void print_status() {
    if (plant_.empty()) return;
    const auto& last = plant_.rbegin()->second;
    if (last.k() + 1 == last_status_k_) return;  // nothing new
    std::int64_t misses = 0;
    for (auto it = plant_.lower_bound(last_status_k_); it != plant_.end(); ++it) misses += (it->second.flags() & 1) != 0;
    misses_seen_ += misses;
    last_status_k_ = last.k() + 1;
    std::fprintf(stderr, "\r[monitor] t=%.3f s  k=%lld  q=%+.5f rad  I=%+.4g A  latency=%.1f us  misses=%lld   ",
                 last.t(), static_cast<long long>(last.k()), last.q(), last.current_applied(),
                 last.command_latency_ns() / 1e3, static_cast<long long>(misses_seen_));
  }

  void write_outputs() {
    std::vector<TrajectoryRow> rows;
    rows.reserve(plant_.size());
    std::vector<double> latency_us, period_err_us, ctrl_period_err_us, compute_us;
    std::int64_t misses = 0;
    std::ofstream timing(dir_ + "/timing.csv");
    timing << "k,t,command_latency_us,plant_period_error_us,controller_period_error_us,compute_us,deadline_miss,"
              "watchdog,late\n";
    const msg::ControllerSample* held = nullptr;
    for (const auto& [k, p] : plant_) {
      auto c = controller_.find(k);
      if (c != controller_.end()) held = &c->second;
      TrajectoryRow r;
      r.k = k;
      r.t = p.t();
      r.q = p.q();
      r.qdot = p.qdot();
      r.current_applied = p.current_applied();
      r.tau_dis = p.tau_dis();
      r.q_meas = p.q_meas();
      r.v_meas = p.v_meas();
      if (held) {
        r.q_ref = held->q_ref();
        r.current = held->current();
        r.tau_dis_hat = held->tau_hat();
        r.qdd_des = held->qdd_des();
      }
      rows.push_back(r);
      const bool miss = (p.flags() & 1) != 0;
      misses += miss;
      if (p.command_latency_ns() >= 0) latency_us.push_back(p.command_latency_ns() / 1e3);
      period_err_us.push_back(p.period_error_ns() / 1e3);
      char line[256];
      const bool has_c = c != controller_.end();
      std::snprintf(line, sizeof line, "%lld,%.9g,%.3f,%.3f,%.3f,%.3f,%d,%d,%d\n", static_cast<long long>(k), p.t(),
                    p.command_latency_ns() / 1e3, p.period_error_ns() / 1e3,
                    has_c ? c->second.period_error_ns() / 1e3 : 0.0, has_c ? c->second.compute_ns() / 1e3 : 0.0,
                    miss ? 1 : 0, (p.flags() & 2) ? 1 : 0, (p.flags() & 4) ? 1 : 0);
      timing << line;
      if (has_c) {
        ctrl_period_err_us.push_back(c->second.period_error_ns() / 1e3);
        compute_us.push_back(c->second.compute_ns() / 1e3);
      }
    }
    write_trajectory_csv(dir_ + "/trajectory.csv", rows);
    const bool diverged = plant_end_.is_object() && plant_end_.value("diverged", false);
    std::optional<double> t_div;
    if (diverged && plant_end_["t_diverge"].is_number()) t_div = plant_end_["t_diverge"].get<double>();
    json j = summary_json(summarize(s_, rows, diverged, t_div));
    auto pct = [](const Percentiles& p) {
      return json{{"count", p.count}, {"p50", p.p50}, {"p90", p.p90}, {"p99", p.p99},
                  {"p99_9", p.p999}, {"max", p.max},  {"mean", p.mean}};
    };
    const std::int64_t published = plant_end_.is_object() ? plant_end_.value("telemetry_published", std::int64_t{-1}) : -1;
    const std::int64_t rejected = (plant_end_.is_object() ? plant_end_.value("rejected_commands", std::int64_t{0}) : 0) +
                                  (controller_end_.is_object() ? controller_end_.value("rejected_states", std::int64_t{0}) : 0);
    j["command"] = "run";
    j["mode"] = to_string(s_.mode);
    j["scenario"] = scenario_json(s_);
    j["timing"] = json{{"command_latency_us", pct(percentiles(latency_us))},
                       {"plant_period_error_us", pct(percentiles(period_err_us))},
                       {"controller_period_error_us", pct(percentiles(ctrl_period_err_us))},
                       {"controller_compute_us", pct(percentiles(compute_us))},
                       {"deadline_misses", misses},
                       {"deadline_miss_pct", rows.empty() ? 0.0 : 100.0 * misses / static_cast<double>(rows.size())},
                       {"rejected_samples", rejected},
                       {"watchdog_trips", plant_end_.is_object() ? plant_end_.value("watchdog_trips", watchdog_trips_)
                                                                 : watchdog_trips_},
                       {"samples_published", published},
                       {"samples_received", static_cast<std::int64_t>(plant_.size())},
                       {"controller_samples_received", static_cast<std::int64_t>(controller_.size())}};
    j["plant"] = plant_end_;
    j["controller"] = controller_end_;
    j["run_id"] = runtime::run_id_text(id_.run_id);
    j["scenario_digest"] = id_.digest;
    j["version"] = version();
    j["foreign_samples"] = foreign_;
    j["deterministic"] = s_.mode == TimingMode::lockstep && plant_end_.is_object() && plant_end_.value("deterministic", false);
    json missing = json::array();
    if (!plant_end_.is_object()) missing.push_back("plant end record (the plant did not finish)");
    if (!controller_end_.is_object()) missing.push_back("controller end record (the controller did not finish)");
    if (published >= 0 && static_cast<std::int64_t>(rows.size()) < published) {
      missing.push_back("telemetry: " + std::to_string(published - static_cast<std::int64_t>(rows.size())) +
                        " of " + std::to_string(published) + " samples");
    }
    j["complete"] = missing.empty();
    j["missing"] = missing;
    write_json(dir_ + "/summary.json", j);
    std::cerr << "doblab-monitor: wrote " << dir_ << " (" << rows.size() << " samples)\n";
  }

  const NodeOptions& opt_;
  const Scenario& s_;
  std::string dir_;
  SessionIdentity id_;
  Participant dds_;
  TelemetryReader telemetry_r_;
  StatusReader status_r_;
  EventReader event_r_;
  TrustedWriters plants_;
  TrustedWriters controllers_;
  std::int64_t foreign_ = 0;
  std::ofstream events_;
  std::map<std::int64_t, msg::PlantSample> plant_;
  std::map<std::int64_t, msg::ControllerSample> controller_;
  json plant_end_;
  json controller_end_;
  std::int64_t watchdog_trips_ = 0;
  std::int64_t last_status_k_ = 0;
  std::int64_t misses_seen_ = 0;
  std::unique_ptr<dashboard::LiveDashboard> dash_;
};

}  // namespace

int main(int argc, char** argv) {
  return node_main<MonitorNode>(argc, argv, "doblab-monitor",
                                "The monitor: records the run directory and prints a live status.");
}
