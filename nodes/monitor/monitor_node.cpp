// doblab-monitor: subscriber-only monitor (docs/design.md §3, §6, §9). It only ever receives, so it
// cannot slow the loop. A thin adapter: DDS readers → MonitorEngine (join, metrics, trust,
// completeness: core/runtime/monitor_engine.hpp) → RunRecord (trajectory.csv, timing.csv,
// events.jsonl, written as the run goes) and the live dashboard; summary.json at the end.
// `--resume` (a restarted monitor): the record on disk is reopened and continued; what was
// missed while down comes from the record writers' transient-local history. A robot (docs/design.md
// §12) is recorded by one engine per joint (core/runtime/robot_monitor.hpp) into trajectory.csv
// with its axis column; --resume and --http are one axis's so far.
#include <filesystem>
#include <iostream>

#include "core/base/json_file.hpp"
#include "core/base/run_dir_lock.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/monitor_driver.hpp"
#include "core/base/http_address.hpp"
#include "core/runtime/robot_monitor.hpp"
#include "dashboard/foxglove_server.hpp"
#include "core/runtime/run_record.hpp"
#include "nodes/monitor/record_fanout.hpp"
#include "nodes/monitor/session_picker.hpp"
#include "nodes/node_main.hpp"
#include "session/monitor_handoff.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"

using namespace doblab;
using namespace doblab::transport;
using nlohmann::json;

namespace {

using TelemetryBatch = runtime::RecordBatch<runtime::TelemetryRecord>;
using StatusBatch = runtime::RecordBatch<runtime::ControllerRecord>;

class MonitorNode : runtime::Inbox<TelemetryBatch>, runtime::Inbox<StatusBatch>, runtime::Inbox<runtime::EventRecord>,
                    runtime::MonitorTicks {
 public:
  MonitorNode(const NodeOptions& o, const Scenario& s)
      : opt_(o),
        s_(s),
        dir_(o.out.value_or(s.output_dir + "/" + s.name + "-run")),
        id_(SessionIdentity::of(s, session_run_id(o, s, "doblab-monitor"))),
        dash_(monitor::open_dashboard(o, s, dir_, id_.run_id, dash_error_)),
        dds_(s.network.domain, s.network.profile, dash_ ? "doblab-monitor " + dash_->url() : "doblab-monitor",
             runtime::encode_tag(id_.tag("monitor")), id_.partition(), credentials(s.network.security, "monitor", s.network.domain)),
        telemetry_r_(dds_, TelemetryTopic::name, TelemetryTopic::reader_qos(s)),
        status_r_(dds_, ControllerStatusTopic::name, ControllerStatusTopic::reader_qos(s)),
        event_r_(dds_, EventTopic::name, EventTopic::reader_qos(s)),
        plants_(dds_, "plant", id_.run_id, id_.digest),
        controllers_(dds_, "controller", id_.run_id, id_.digest),
        launchers_(dds_, "launcher", id_.run_id, id_.digest),
        handoff_(dds_, s),
        record_(dir_, s.output_precision, /*with_axis=*/s.robot && s.axes.size() > 1),
        out_(record_, s.sample_time) {
    const std::string run_id = runtime::run_id_text(id_.run_id);
    if (s.robot) {
      robot_ = std::make_unique<runtime::RobotMonitor>(
          s, run_id, id_.digest, record_,
          [this](std::size_t axis, const runtime::JoinedSample& j) {
            if (fox_) fox_->push(monitor::foxglove_sample(axis, j.row));
            if (out_.dash_) page_rows_.row(*out_.dash_, axis, j);
          },
          [this](const json& e) {
            monitor::foxglove_event(fox_.get(), e, s_.sample_time);
            if (out_.dash_) monitor::dashboard_event(*out_.dash_, e);  // every joint's: a coupled arm's
          });
    } else {
      engine_ = std::make_unique<runtime::MonitorEngine>(s, run_id, id_.digest, out_);
    }
  }

  int run() {
    if (s_.robot && opt_.resume) {
      std::cerr << "doblab-monitor: --resume: a resumed record is one axis's so far (docs/design.md §12)\n";
      return 2;
    }
    if (opt_.foxglove && !open_foxglove()) return 2;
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
    if (dash_) page_rows_.flush(*dash_);
    if (dash_) dash_->finish(1.0);  // the end of the run reaches the pages before the server stops
    if (fox_) fox_->finish();
    return rc;
  }

 private:
  // --foxglove: the Foxglove WebSocket feed (dashboard/foxglove_server.hpp), before the session
  // is joined, so that a client can connect first; false (exit 2) when it cannot bind.
  bool open_foxglove() {
    const auto [addr, port] = parse_http_address(*opt_.foxglove);
    try {
      fox_ = std::make_unique<dashboard::FoxgloveServer>(
          dashboard::FoxgloveServer::Options{addr, port, s_.robot ? s_.axes.size() : 1});
      fox_->start();
    } catch (const std::exception& e) {
      std::cerr << "doblab-monitor: " << e.what() << "\n";
      return false;
    }
    out_.fox_ = fox_.get();
    std::cerr << "doblab-monitor: foxglove at " << fox_->url() << "\n";
    return true;
  }

  int record() {
    std::filesystem::create_directories(dir_);
    // Started by hand: one writer per directory (under doblab run, the launcher holds the lock).
    if (!opt_.parent_pid) {
      if (const auto busy = lock_run_dir(dir_)) {
        std::cerr << "doblab-monitor: " << *busy << "\n";
        return 2;
      }
    }
    bool controller_expected = true;
    if (opt_.resume) {
      if (const std::string why = foreign_record(); !why.empty()) {
        std::cerr << "doblab-monitor: --resume refused: " << why << "\n";
        return 2;
      }
      const auto r = record_.resume();
      if (const std::string why = bad_rows(r); !why.empty()) {
        std::cerr << "doblab-monitor: --resume refused: " << why << "\n";
        return 2;
      }
      engine_->restore(r.rows, r.timing, r.events);
      controller_expected = s_.controller.standby ||
                            s_.faults.controller_up_at_monitor_restart(r.rows.empty() ? 0 : r.rows.back().k + 1);
      std::cerr << "doblab-monitor: resuming " << dir_ << " after " << r.rows.size() << " rows"
                << (r.torn_lines ? " (a torn last line dropped)" : "") << "\n";
    } else {
      record_.create();
    }
    const auto t = std::chrono::milliseconds(static_cast<long>(opt_.match_timeout * 1000));
    join_session(dds_, id_, t, "doblab-monitor");
    write_run_identity(dir_, s_, runtime::run_id_text(id_.run_id), id_.digest);
    // A controller crashed for good before this monitor came back is waited for by no one.
    const int writers = (controller_expected ? 2 : 1) + handoff_.own_writers();
    const std::string unmet = std::string("the plant") + (controller_expected ? " and controller" : "") + " did not appear";
    const std::vector<runtime::ReadinessCondition> ready{
        {unmet, [&] { return telemetry_r_.matched() >= 1; }},
        {unmet, [&] { return !controller_expected || status_r_.matched() >= 1; }},
        {unmet, [&] { return event_r_.matched() >= writers; }}};
    if (!await_ready(Readiness::in_order, ready, opt_, s_, "doblab-monitor", dds_, id_)) return 3;
    runtime::MonitorPorts ports{clock_, *this, *this, *this, plants_, controllers_, launchers_, *this, std::cerr};
    runtime::Recording& recording = robot_ ? static_cast<runtime::Recording&>(*robot_) : *engine_;
    LoopProfile profile;
    profile.start();
    const int rc = runtime::MonitorDriver(recording, ports).run();
    profile.stop();
    recording.poll(true);
    record_.flush();
    json summary = recording.summary();
    summary["secure"] = s_.network.security.enabled;  // DDS Security on this run's participants
    if (fox_) {  // who the live feed dropped (slow or bad clients) and what it could not carry
      summary["foxglove"] = {{"url", fox_->url()}, {"clients_dropped", fox_->clients_dropped()},
                             {"samples_overflow", fox_->overflow()}};
    }
    if (opt_.profile) {  // the monitor's threads over the run (its loop: this thread's driver)
      json monitor;
      profile.add_to(monitor, false, true);
      summary["monitor_profile"] = monitor["profile"];
    }
    write_json(dir_ + "/summary.json", summary);
    std::cerr << "doblab-monitor: wrote " << dir_ << " (" << recording.rows_written() << " samples"
              << (robot_ ? " of " + std::to_string(s_.axes.size()) + " joints" : "") << ")\n";
    return rc;
  }

  // A record to resume is this session's: its run.json names this run id and scenario digest.
  std::string foreign_record() const {
    const std::string path = dir_ + "/run.json";
    if (!std::filesystem::exists(dir_ + "/trajectory.csv")) return "";  // nothing to resume: a fresh record
    const JsonFile f = read_json_object_file(path);  // never blocks on a FIFO; bounded
    if (f.error) return path + ": " + *f.error + ": the record cannot be traced to this session";
    const json& j = f.value;
    const std::string want = runtime::run_id_text(id_.run_id);
    if (!j["run_id"].is_string() || j["run_id"].get<std::string>() != want) {
      return path + " names run " + j["run_id"].dump() + ", this session is " + want + " (another run's record)";
    }
    if (!j["scenario_digest"].is_string() || j["scenario_digest"].get<std::string>() != id_.digest) {
      return path + " has scenario digest " + j["scenario_digest"].dump() + ", this session's is " + id_.digest;
    }
    return "";
  }

  // The kept rows are k = 0, 1, 2, … in order and within the run.
  std::string bad_rows(const runtime::RunRecord::Restored& r) const {
    std::string why;
    std::int64_t next = 0;
    r.rows.for_each([&](const TrajectoryRow& row) {
      if (why.empty() && row.k != next) {
        why = dir_ + "/trajectory.csv: row " + std::to_string(next + 1) + " has k " + std::to_string(row.k) + ", expected " +
              std::to_string(next) + " (the rows of one run are k = 0, 1, 2, ...)";
      }
      ++next;
    });
    if (why.empty() && next > s_.samples()) {
      why = dir_ + "/trajectory.csv holds " + std::to_string(next) + " rows, the run has " + std::to_string(s_.samples()) +
            " samples";
    }
    return why;
  }

  // ---- the driver's ports over DDS: the records as they arrive, in the wire's order ----
  bool take(runtime::Arrival<TelemetryBatch>& out) override { return take_batch(telemetry_r_, tm_, out); }
  bool take(runtime::Arrival<StatusBatch>& out) override { return take_batch(status_r_, cs_, out); }
  template <class Reader, class Wire, class Batch>
  bool take_batch(Reader& r, Wire& wire, runtime::Arrival<Batch>& out) {
    if (!r.take(wire, info_)) return false;
    out.sample.axis = wire.axis();
    out.sample.records.clear();  // keeps its capacity
    for (const auto& x : wire.samples()) out.sample.records.push_back(from_sample(x));
    out.writer = writer_prefix(info_);
    return true;
  }
  bool take(runtime::Arrival<runtime::EventRecord>& out) override {
    do {
      if (!event_r_.take(ev_, info_)) return false;
    } while (handoff_.own(ev_, info_, plants_));
    out.sample = {ev_.k(), ev_.stamp_ns(), ev_.source(), ev_.kind(), ev_.detail(), ev_.axis()};
    out.writer = writer_prefix(info_);
    return true;
  }
  // One wait for the pass, on the telemetry reader (the driver waits only on that one).
  bool wait(std::int64_t timeout_ns) override { return telemetry_r_.wait(std::chrono::nanoseconds(timeout_ns)); }
  void pass() override {
    if (picker_) picker_->drain();
    record_.flush();
    handoff_.answer([this] { return !engine_ || engine_->join().controller_records_released(); });
  }
  // The session picker: every session announced on the domain whose plant is alive (or ours),
  // with the URL of its monitor's page when one serves it; refreshed about once a second.
  void status_tick() override {
    if (picker_ && ++status_ticks_ % 2 == 1) dash_->feed().set_sessions(picker_->list());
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
  MonitorHandoff handoff_;  // lockstep: rows written before this monitor is killed
  std::unique_ptr<dashboard::FoxgloveServer> fox_;  // --foxglove
  runtime::RunRecord record_;
  monitor::Fanout out_;
  std::unique_ptr<runtime::MonitorEngine> engine_;  // one axis
  std::unique_ptr<runtime::RobotMonitor> robot_;    // several (robot:)
  MonotonicClock clock_;
  eprosima::fastdds::dds::SampleInfo info_;
  msg::Telemetry tm_;
  msg::ControllerStatus cs_;
  msg::Event ev_;
  std::unique_ptr<monitor::SessionPicker> picker_;
  monitor::PageRows page_rows_{monitor::page_axis(opt_), s_.robot && s_.robot->model == RobotModel::planar_2r};
  std::int64_t status_ticks_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  return node_main<MonitorNode>(argc, argv, "doblab-monitor",
                                "The monitor: records the run directory and prints a live status.");
}
