// doblab-plant: DDS ports around runtime::PlantEngine and its drivers (core/runtime/
// plant_lockstep_driver.hpp, plant_realtime_driver.hpp), which hold the logic. The plant owns
// the session: it announces it on doblab/session and runs every loop and record topic in the
// partition doblab.<run id>; commands count only from the session's controller (writers of live
// participants tagged role=controller with this run and digest). A robot (docs/design.md §12)
// runs one plant engine per joint (core/runtime/robot_plant.hpp), in lockstep or realtime:
// states, commands, telemetry and events carry the joint's axis (the topics are keyed by it).
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/runtime/background_batcher.hpp"
#include "core/runtime/plant_lockstep_driver.hpp"
#include "core/runtime/plant_realtime_driver.hpp"
#include "core/runtime/robot_lockstep_driver.hpp"
#include "core/runtime/robot_realtime_driver.hpp"
#include "transport/arrival_inbox.hpp"
#include "session/fault_hold.hpp"
#include "nodes/node_main.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"
#include "transport/topic_ports.hpp"

using namespace doblab;
using namespace doblab::transport;
using nlohmann::json;

namespace {

class PlantNode : public runtime::EventSink, runtime::RecordSink<runtime::TelemetryRecord>, runtime::ProgressSink,
                  runtime::FaultGate {
 public:
  PlantNode(const NodeOptions& o, const Scenario& s)
      : opt_(o),
        s_(s),
        id_(SessionIdentity::of(s, o.run_id.value_or(runtime::new_run_id()))),
        scheduling_(realtime_scheduling_json(s, "doblab-plant")),
        dds_(s.network.domain, s.network.profile, "doblab-plant", runtime::encode_tag(id_.tag("plant")),
             id_.partition(), credentials(s.network.security, "plant", s.network.domain)),
        states_(dds_, StateTopic::writer_qos(s)),
        commands_(dds_, CommandTopic::reader_qos(s), s.mode == TimingMode::realtime ? &inbox_ : nullptr),
        telemetry_w_(dds_, TelemetryTopic::name, TelemetryTopic::writer_qos(s)),
        event_w_(dds_, EventTopic::name, EventTopic::writer_qos(s)),
        faults_(dds_, s, id_),
        controllers_(dds_, "controller", id_.run_id, id_.digest) {
    const std::size_t n = s.robot ? s.axes.size() : 1;
    std::vector<runtime::EventSink*> sinks;
    for (std::size_t i = 0; i < n; ++i) {
      const auto axis = static_cast<std::uint32_t>(i);
      telemetry_.push_back(std::make_unique<Batcher>(s.network.telemetry_batch,
                                                     group_writer<msg::Telemetry, runtime::TelemetryRecord>(telemetry_w_, axis)));
      if (!s.robot) continue;  // one axis: the node's own event() (axis 0)
      axis_events_.push_back(std::make_unique<AxisEventOut>(event_w_, axis, "plant"));
      sinks.push_back(axis_events_.back().get());
    }
    if (s.robot) {
      robot_ = std::make_unique<runtime::RobotPlant>(s, sinks, s.mode == TimingMode::lockstep);
    } else {
      engine_ = std::make_unique<runtime::PlantEngine>(s, *this, s.mode == TimingMode::lockstep);
    }
  }

  void event(const std::string& kind, std::int64_t k, const std::string& detail) override {
    publish_event(event_w_, runtime::kAxis, "plant", kind, k, detail);
  }

  int run() {
    // A second plant of the same run id would split the session: refuse (exit 2).
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    if (dds_.peers().alive_members("plant", id_.run_id) > 0) {
      throw SessionError("doblab-plant: another plant already owns session " + runtime::run_id_text(id_.run_id));
    }
    announcer_.emplace(dds_, s_, id_);
    std::cerr << "doblab-plant: session " << runtime::run_id_text(id_.run_id) << " (" << s_.name << ", digest "
              << id_.digest << ")\n";
    if (!match()) return 3;
    // Progress (doblab/progress) leaves from the announcer's thread: realtime every 2 ms (the
    // launcher times realtime faults from it), lockstep every 20 ms (process faults hold the
    // plant at their sample, so nothing is timed from it).
    announcer_->start_progress(std::chrono::milliseconds(s_.mode == TimingMode::realtime ? 2 : 20));
    event("mode", 0, json{{"mode", to_string(s_.mode)}, {"samples", s_.samples()},
                          {"run_id", runtime::run_id_text(id_.run_id)}}.dump());
    runtime::PlantPorts ports{clock_, states_, *this, controllers_, *this, *this, std::cerr};
    const std::int64_t t0 = monotonic_ns();
    profile_.start();
    int rc = 0;
    if (robot_) {
      rc = run_robot();
    } else if (s_.mode == TimingMode::lockstep) {
      runtime::PlantLockstepDriver driver(s_, *engine_, ports, commands_, *this);
      rc = driver.run();
      states_resent_ = driver.states_resent();
    } else {
      loop_scheduling(s_, "doblab-plant", scheduling_);  // fifo_threads: loop
      pin_loop_thread(s_, "doblab-plant", scheduling_);
      rc = runtime::PlantRealtimeDriver(s_, *engine_, ports, inbox_).run();
    }
    profile_.stop();
    finish(static_cast<double>(monotonic_ns() - t0) * 1e-9);
    return rc;
  }

 private:
  // The session's own nodes joined and matched with our endpoints, not just any reader.
  bool match() {
    std::vector<GuidPrefix> controller, monitor, both;
    const auto members = [&] {
      dds_.peers().members("controller", id_.run_id, id_.digest, controller);
      dds_.peers().members("monitor", id_.run_id, id_.digest, monitor);
      both = controller;
      both.insert(both.end(), monitor.begin(), monitor.end());
    };
    const bool standby = s_.controller.standby, monitor_expected = opt_.expect_monitor;
    const std::vector<runtime::ReadinessCondition> ready{
        {"no doblab launcher in the session (the process faults of `faults:` are executed by `doblab run`)",
         [&] { return !faults_.any() || faults_.launcher_present(); }},
        {"no doblab-controller joined the session", [&] { return !controller.empty(); }},
        {robot_ ? "fewer doblab-controllers joined than the robot's " + std::to_string(controllers_wanted()) +
                      " (robot.controller_processes: " + to_string(s_.robot->controller_processes) + ")"
                : std::string("no doblab-controller joined the session"),
         [&] { return controller.size() >= controllers_wanted(); }},
        {"the hot-standby doblab-controller did not join the session (controller.standby: true)",
         [&] { return !standby || controller.size() >= 2; }},
        {"no doblab-monitor joined the session", [&] { return !monitor_expected || !monitor.empty(); }},
        {"no doblab-controller subscribed to doblab/state", [&] { return states_.writer().matched_with(controller); }},
        {"no doblab-controller publishes doblab/command", [&] { return commands_.reader().matched() >= 1; }},
        {"no doblab-monitor subscribed to doblab/telemetry", [&] { return telemetry_w_.matched_with(monitor); }},
        {"the session's nodes did not subscribe to doblab/event", [&] { return event_w_.matched_with(both); }}};
    if (!await_ready(Readiness::all_at_once, ready, opt_, s_, "doblab-plant", dds_, id_, members)) {
      return false;
    }
    // Give the remote side time to match our endpoints too before the first sample.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return true;
  }

  // A robot's loop: lockstep, or realtime with the loop thread's scheduling as for one axis.
  int run_robot() {
    runtime::RobotPlantPorts ports{clock_, states_, {}, controllers_, *this, *this, std::cerr};
    for (auto& t : telemetry_) ports.telemetry.push_back(t.get());
    if (s_.mode == TimingMode::lockstep) {
      runtime::RobotLockstepDriver driver(s_, *robot_, ports, commands_, *this);
      const int rc = driver.run();
      states_resent_ = driver.states_resent();
      return rc;
    }
    loop_scheduling(s_, "doblab-plant", scheduling_);
    pin_loop_thread(s_, "doblab-plant", scheduling_);
    return runtime::RobotRealtimeDriver(s_, *robot_, ports, inbox_).run();
  }

  std::size_t controllers_wanted() const { return s_.robot ? s_.robot->controller_count(s_.axes.size()) : 1; }
  std::int64_t k() const { return robot_ ? robot_->k() : engine_->k(); }
  double t() const { return robot_ ? robot_->t() : engine_->t(); }

  // ---- the drivers' ports over DDS ----
  // The record leaves on the batcher's thread (serialised and written there, not in the loop).
  void push(const runtime::TelemetryRecord& r) override { telemetry_[0]->push(r); }
  void set_k(std::int64_t k) override { announcer_->set_k(k); }
  // Lockstep process faults (session/fault_hold.hpp): simulated time holds at this sample.
  bool hold_at(std::int64_t k) override {
    if (!faults_.due(k)) return true;  // the common sample: nothing to hold for, nothing to look at
    const bool held = faults_.hold_at(k, hold_hooks_);
    if (faults_.unconfirmed() && engine_) engine_->wall_clock_decision(*faults_.unconfirmed());
    return held;
  }
  const FaultHold::Hooks hold_hooks_{
      [this](const ProcessStep& step, std::size_t index) {
        // Before the monitor is killed, every state of the samples before this one reaches it: it
        // then writes every row it holds a controller record for (docs/faults.md).
        if (step.node == "monitor" && step.action == ProcessAction::kill) {
          for (auto& t : telemetry_) t->flush();
          telemetry_w_.wait_acknowledged(std::chrono::seconds(5));
        }
        event("fault_hold", k(),
              json{{"step", index}, {"fault", step.fault}, {"action", to_string(step.action)}, {"node", step.node},
                   {"t", t()}}.dump());
      },
      [this](const std::string& node, const std::vector<GuidPrefix>& fresh) {
        return (node == "controller" ? states_.writer().matched_with(fresh) : telemetry_w_.matched_with(fresh)) &&
               event_w_.matched_with(fresh);
      },
      [] { return stop_requested(); }};

  void finish(double loop_seconds) {
    announcer_->stop_progress();
    for (auto& t : telemetry_) t->stop();
    telemetry_w_.wait_acknowledged(std::chrono::seconds(5));
    for (std::size_t i = 0; i < telemetry_.size(); ++i) {
      const json detail = end_detail(i, loop_seconds);
      if (robot_) {
        axis_events_[i]->event("end", k(), detail.dump());
      } else {
        event("end", k(), detail.dump());
      }
      std::cerr << "doblab-plant: done" << (robot_ ? " (axis " + std::to_string(i) + ")" : "") << ": " << detail.dump() << "\n";
    }
    event_w_.wait_acknowledged(std::chrono::seconds(5));
    if (announcer_) announcer_->progress(k(), "finished");
  }

  // The end record of joint i (the only one of a single axis).
  json end_detail(std::size_t i, double loop_seconds) const {
    const Batcher& tm = *telemetry_[i];
    json detail = robot_ ? robot_->joint(i).end_record() : engine_->end_record();
    detail["samples"] = tm.published();
    detail["telemetry_published"] = tm.published();
    detail["telemetry_stalls"] = tm.stalls();
    detail["states_resent"] = states_resent_;
    detail["inbox_overflow"] = inbox_.overflow();
    detail["loop_seconds"] = loop_seconds;
    detail["steps_per_second"] = loop_seconds > 0 ? static_cast<double>(tm.published()) / loop_seconds : 0.0;
    detail["run_id"] = runtime::run_id_text(id_.run_id);
    if (robot_) detail["axis"] = i;
    if (!scheduling_.is_null()) detail["scheduling"] = scheduling_;
    profile_.add_to(detail, s_.mode == TimingMode::realtime, opt_.profile);
    return detail;
  }

  LoopProfile profile_;  // the loop thread's switches; every thread's time with --profile
  const NodeOptions& opt_;
  const Scenario& s_;
  SessionIdentity id_;
  json scheduling_;  // before dds_: DDS threads inherit the realtime policy
  ArrivalInbox<msg::Command, runtime::CommandMsg> inbox_;  // realtime: stamps arrivals
  Participant dds_;
  TopicOutbox<StateTopic> states_;
  TopicInbox<CommandTopic> commands_;  // lockstep: the reader's queue; realtime: inbox_ listens
  TelemetryWriter telemetry_w_;
  EventWriter event_w_;
  FaultHold faults_;
  using Batcher = runtime::BackgroundBatcher<runtime::TelemetryRecord>;
  std::vector<std::unique_ptr<Batcher>> telemetry_;  // per joint (one for a single axis)
  std::vector<std::unique_ptr<AxisEventOut>> axis_events_;  // a robot's, per joint: doblab/event with its axis
  TrustedWriters controllers_;
  std::unique_ptr<runtime::PlantEngine> engine_;  // one axis
  std::unique_ptr<runtime::RobotPlant> robot_;     // several (robot:)
  MonotonicClock clock_;
  std::optional<SessionAnnouncer> announcer_;
  std::int64_t states_resent_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  return node_main<PlantNode>(argc, argv, "doblab-plant",
                              "The plant node: servo simulation, sensor sampling, ZoH, watchdog; owns the session.");
}
