// doblab-monitor: subscriber-only monitor (DESIGN.md §3, §6, §9). It only ever receives, so it
// cannot slow the loop. A thin adapter: DDS readers → MonitorEngine (join, metrics, trust,
// completeness: core/runtime/monitor_engine.hpp) → RunRecord (trajectory.csv, timing.csv,
// events.jsonl, written as the run goes) and the live dashboard; summary.json at the end.
// `--resume` (a restarted monitor): the record on disk is reopened and continued; what was
// missed while down comes from the record writers' transient-local history.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/run_identity.hpp"
#include "core/run_output.hpp"
#include "core/runtime/monitor_engine.hpp"
#include "core/runtime/run_record.hpp"
#include "dashboard/live_dashboard.hpp"
#include "monitor/session_picker.hpp"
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

// Rows go to the files and, with --http, to the page (the same joined rows).
class Fanout : public runtime::RowSink {
 public:
  explicit Fanout(runtime::RunRecord& r) : record_(r) {}
  void row(const runtime::JoinedSample& s) override {
    record_.row(s);
    if (dash_) dash_->feed().push(s);
  }
  void event(const json& e) override {
    record_.event(e);
    if (dash_) dash_->feed().push_event({e["k"].get<std::int64_t>(), e["source"].get<std::string>(), e["kind"].get<std::string>(),
                                         e["detail"].dump()});
  }
  dashboard::LiveDashboard* dash_ = nullptr;

 private:
  runtime::RunRecord& record_;
};

// --http: the page is bound before the participant exists, so that the participant's name can
// carry its URL ("doblab-monitor http://127.0.0.1:PORT/"): the other sessions' pages find it in
// discovery and their session pickers link to it.
std::unique_ptr<dashboard::LiveDashboard> open_dashboard(const NodeOptions& o, const Scenario& s,
                                                         const std::string& dir, std::uint64_t run_id,
                                                         std::string& error) {
  if (!o.http) return nullptr;
  try {
    return std::make_unique<dashboard::LiveDashboard>(*o.http, s,
                                                      json{{"dir", dir}, {"run_id", runtime::run_id_text(run_id)}});
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
}

class MonitorNode {
 public:
  MonitorNode(const NodeOptions& o, const Scenario& s)
      : opt_(o),
        s_(s),
        dir_(o.out.value_or(s.output_dir + "/" + s.name + "-run")),
        id_(SessionIdentity::of(s, session_run_id(o, s))),
        dash_(open_dashboard(o, s, dir_, id_.run_id, dash_error_)),
        dds_(s.network.domain, s.network.profile, dash_ ? "doblab-monitor " + dash_->url() : "doblab-monitor",
             runtime::encode_tag(id_.tag("monitor")), id_.partition(), credentials(s.network.security, "monitor")),
        telemetry_r_(dds_, kTelemetryTopic, record_reader_qos(s)),
        status_r_(dds_, kControllerStatusTopic, record_reader_qos(s)),
        event_r_(dds_, kEventTopic, event_reader_qos(s)),
        plants_(dds_, "plant", id_.run_id, id_.digest),
        controllers_(dds_, "controller", id_.run_id, id_.digest),
        launchers_(dds_, "launcher", id_.run_id, id_.digest),
        record_(dir_, s.output_precision),
        out_(record_),
        engine_(s, runtime::run_id_text(id_.run_id), id_.digest, out_) {}

  int run() {
    if (opt_.http) {  // the live page: its own threads; the loop only pushes into its lock-free feed
      if (!dash_) {
        std::cerr << "doblab-monitor: --http " << *opt_.http << ": " << dash_error_ << "\n";
        return 2;
      }
      out_.dash_ = dash_.get();
      picker_ = std::make_unique<monitor::SessionPicker>(dds_, id_.run_id, dash_->url());
      std::cerr << "doblab-monitor: dashboard at " << dash_->url() << "\n";
    }
    const int rc = record();
    if (dash_) dash_->finish(1.0);  // the end of the run reaches the pages before the server stops
    return rc;
  }

 private:
  int record() {
    std::filesystem::create_directories(dir_);
    if (opt_.resume) {
      const auto r = record_.resume();
      engine_.restore(r.rows, r.timing, r.events);
      std::cerr << "doblab-monitor: resuming " << dir_ << " after " << r.rows.size() << " rows"
                << (r.torn_lines ? " (a torn last line dropped)" : "") << "\n";
    } else {
      record_.create();
    }
    const auto t = std::chrono::milliseconds(static_cast<long>(opt_.match_timeout * 1000));
    join_session(dds_, id_, t, "doblab-monitor");
    write_run_identity(dir_, s_, runtime::run_id_text(id_.run_id), id_.digest);
    if (!telemetry_r_.wait_for_match(1, t) || !status_r_.wait_for_match(1, t) || !event_r_.wait_for_match(2, t)) {
      std::cerr << "doblab-monitor: the plant and controller did not appear within " << opt_.match_timeout
                << " s (domain " << s_.network.domain << ")\n";
      return 3;
    }
    const std::int64_t start = monotonic_ns();
    std::int64_t next_status = start, end_seen = -1, stop_at = -1, progress_at = start;
    std::int64_t last_rows = -1;
    while (true) {
      telemetry_r_.wait(std::chrono::milliseconds(20));
      drain();
      if (picker_) picker_->drain();
      engine_.poll();
      record_.flush();
      const std::int64_t now = monotonic_ns();
      if (now >= next_status) {
        print_status();
        if (picker_ && ++status_ticks_ % 2 == 1) dash_->feed().set_sessions(picker_->list());  // ~1/s
        next_status = now + 500'000'000;
      }
      if (engine_.rows_written() != last_rows) last_rows = engine_.rows_written(), progress_at = now;
      if (engine_.plant_ended() && end_seen < 0) end_seen = now;
      // after the plant's end: wait up to 5 s for stragglers and the controller's end record
      if (engine_.done() && engine_.controller_ended()) break;
      if (end_seen >= 0 && now - end_seen > 5'000'000'000LL) break;
      if (stop_requested()) {  // Ctrl-C: a short wait for the plant's final record
        if (stop_at < 0) stop_at = now + 2'000'000'000LL;
        if (engine_.plant_ended() || now > stop_at) break;
      }
      if (end_seen < 0 && now - progress_at > 30'000'000'000LL) {
        std::cerr << "\ndoblab-monitor: no telemetry for 30 s and no end of run: giving up\n";
        finish();
        return 1;
      }
    }
    std::cerr << "\n";
    finish();
    return engine_.plant_ended() ? 0 : 1;
  }

  // Records only from the session's plant and controller (the engine counts the rest as foreign).
  void drain() {
    eprosima::fastdds::dds::SampleInfo info;
    msg::Telemetry tm;
    while (telemetry_r_.take(tm, info)) {
      batch_p_.clear();
      for (const auto& p : tm.samples()) batch_p_.push_back(from_sample(p));
      engine_.telemetry(tm.axis(), batch_p_, plants_.trusted(info));
    }
    msg::ControllerStatus cs;
    while (status_r_.take(cs, info)) {
      batch_c_.clear();
      for (const auto& c : cs.samples()) batch_c_.push_back(from_sample(c));
      engine_.controller_status(cs.axis(), batch_c_, controllers_.trusted(info));
    }
    msg::Event e;
    while (event_r_.take(e, info)) {
      const char* role = plants_.trusted(info) ? "plant" : controllers_.trusted(info) ? "controller"
                         : launchers_.trusted(info)                                 ? "launcher"
                                                                                     : "";
      const bool fresh = engine_.event({e.k(), e.stamp_ns(), e.source(), e.kind(), e.detail()}, role);
      if (fresh && e.kind() != "end" && e.kind() != "mode") {
        std::cerr << "\ndoblab-monitor: event " << e.source() << "/" << e.kind() << " at k=" << e.k() << ": "
                  << e.detail() << "\n";
      }
    }
  }

  void print_status() {
    const auto& r = engine_.last_row();
    if (r.k < 0 || r.k == last_status_k_) return;
    last_status_k_ = r.k;
    std::fprintf(stderr, "\r[monitor] t=%.3f s  k=%lld  q=%+.5f rad  I=%+.4g A  misses=%lld   ", r.t,
                 static_cast<long long>(r.k), r.q, r.current_applied, static_cast<long long>(engine_.deadline_misses()));
  }

  // The session picker: every session announced on the domain whose plant is alive (or ours),
  // with the URL of its monitor's page when one serves it.
  void finish() {
    engine_.poll(true);
    record_.flush();
    write_json(dir_ + "/summary.json", engine_.summary());
    std::cerr << "doblab-monitor: wrote " << dir_ << " (" << engine_.rows_written() << " samples)\n";
  }

  const NodeOptions& opt_;
  const Scenario& s_;
  std::string dir_;
  SessionIdentity id_;
  std::string dash_error_;
  std::unique_ptr<dashboard::LiveDashboard> dash_;
  Participant dds_;
  TelemetryReader telemetry_r_;
  StatusReader status_r_;
  EventReader event_r_;
  TrustedWriters plants_;
  TrustedWriters controllers_;
  TrustedWriters launchers_;
  runtime::RunRecord record_;
  Fanout out_;
  runtime::MonitorEngine engine_;
  std::vector<runtime::TelemetryRecord> batch_p_;
  std::vector<runtime::ControllerRecord> batch_c_;
  std::int64_t last_status_k_ = -1;
  std::unique_ptr<monitor::SessionPicker> picker_;
  std::int64_t status_ticks_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  return node_main<MonitorNode>(argc, argv, "doblab-monitor",
                                "The monitor: records the run directory and prints a live status.");
}
