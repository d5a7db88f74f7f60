// doblab-controller: DDS ports around runtime::ControllerEngine (validation, idempotent resends,
// the step of core/loop/controller.hpp — the same as `doblab simulate`) and runtime::ControllerDriver
// (core/runtime/controller_driver.hpp: the direct and the delayed state path, the main loop).
// It joins the plant's session (same resolved scenario, else exit 2) and accepts states and the
// end of the run only from the session's plant. For a robot (docs/design.md §12) it serves the
// joints of --axes (all without it): one engine, driver and status record per joint, each state
// handed to the engine of its axis (a joint served by another process is not ours: ignored).
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/base/regular_file.hpp"
#include "core/runtime/background_batcher.hpp"
#include "core/runtime/axis_events.hpp"
#include "core/runtime/controller_driver.hpp"
#include "transport/arrival_inbox.hpp"
#include "nodes/node_main.hpp"
#include "session/plant_events.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"
#include "transport/topic_ports.hpp"

using namespace doblab;
using namespace doblab::transport;
using nlohmann::json;

namespace {

class ControllerNode : public eprosima::fastdds::dds::DataReaderListener, public runtime::EventSink,
                       runtime::Outbox<ControllerCheckpoint>, runtime::PlantSignals {
 public:
  ControllerNode(const NodeOptions& o, const Scenario& s)
      : opt_(o),
        s_(s),
        id_(SessionIdentity::of(s, session_run_id(o, s, "doblab-controller"))),
        scheduling_(realtime_scheduling_json(s, "doblab-controller")),
        dds_(s.network.domain, s.network.profile, o.standby ? "doblab-controller-standby" : "doblab-controller",
             runtime::encode_tag(id_.tag("controller")), id_.partition(), credentials(s.network.security, "controller", s.network.domain)),
        commands_(dds_, CommandTopic::writer_qos(s, o.standby)),
        status_w_(dds_, ControllerStatusTopic::name, ControllerStatusTopic::writer_qos(s)),
        event_w_(dds_, EventTopic::name, EventTopic::writer_qos(s)),
        plant_events_(dds_, s, id_, event_w_),
        checkpoint_w_(s.faults.has_warm_restart()
                          ? std::make_unique<CheckpointWriter>(dds_, CheckpointTopic::name, CheckpointTopic::writer_qos())
                          : nullptr),
        plants_(dds_, "plant", id_.run_id, id_.digest),
        state_r_(dds_, StateTopic::name, StateTopic::reader_qos(s)) {
    served_of_axis_.assign(kMaxAxes, -1);
    const std::vector<std::uint32_t> axes = served_axes(o, s);
    for (std::uint32_t axis : axes) {
      served_of_axis_[axis] = static_cast<int>(served_.size());
      served_.push_back(serve(axis));
    }
  }

  ~ControllerNode() override { state_r_.get()->set_listener(nullptr); }

  void event(const std::string& kind, std::int64_t k, const std::string& detail) override {
    publish_event(event_w_, runtime::kAxis, "controller", kind, k, detail);
  }

  // The joints this process serves: --axes, else all of a robot's, else the one axis.
  static std::vector<std::uint32_t> served_axes(const NodeOptions& o, const Scenario& s) {
    if (!o.axes.empty()) return o.axes;
    std::vector<std::uint32_t> all;
    for (std::size_t i = 0; i < (s.robot ? s.axes.size() : 1); ++i) all.push_back(static_cast<std::uint32_t>(i));
    return all;
  }

  int run() {
    if (opt_.warm_start) {  // a warm restart: the memory of the controller that crashed
      const FileText f = read_regular_file(*opt_.warm_start, 1 << 16);
      if (f.error) throw SessionError("doblab-controller: --warm-start " + *opt_.warm_start + ": " + *f.error);
      try {
        engine().restore(checkpoint_from_text(f.text, *opt_.warm_start));
      } catch (const std::runtime_error& e) {
        throw SessionError(std::string("doblab-controller: --warm-start: ") + e.what());
      }
      std::cerr << "doblab-controller: warm start from the checkpoint of state k=" << engine().last_k() << "\n";
    }
    const auto t = std::chrono::milliseconds(static_cast<long>(opt_.match_timeout * 1000));
    join_session(dds_, id_, t, "doblab-controller");
    const bool monitor_expected = opt_.expect_monitor;
    const std::vector<runtime::ReadinessCondition> ready{
        {"no doblab-plant publishes doblab/state", [&] { return state_r_.matched() >= 1; }},
        {"no doblab-plant subscribed to doblab/command", [&] { return commands_.writer().matched() >= 1; }},
        {"no doblab-plant publishes doblab/event", [&] { return plant_events_.plant_present(); }},
        {"no doblab-monitor subscribed to doblab/controller_status",
         [&] { return !monitor_expected || session_subscribed(dds_, id_, "monitor", status_w_); }}};
    if (!await_ready(Readiness::in_order, ready, opt_, s_, "doblab-controller", dds_, id_)) return 3;
    // Answer states only now: a status record published before the monitor's reader matched
    // would be lost to the record (a restarted controller starts under a running session).
    const bool delayed = driver().delayed();  // one axis only (a robot's state path is direct: robot_plant.hpp)
    profile_.start();  // the loop thread: this one when delayed, else the listener's (loop_thread)
    DataReaderListener* listener = delayed ? static_cast<DataReaderListener*>(&inbox_) : this;
    state_r_.get()->set_listener(listener, eprosima::fastdds::dds::StatusMask::data_available());
    // What arrived before (the inbox, a single-producer ring, waits for the next arrival instead).
    if (!delayed) take_states(state_r_.get());
    if (delayed) loop_scheduling(s_, "doblab-controller", scheduling_);  // the answering thread
    const int rc = driver().run();  // the first joint's driver waits for the end for all
    finish();
    return rc;
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    loop_scheduling(s_, "doblab-controller", scheduling_);  // fifo_threads: loop — the listener answers
    profile_.loop_thread();
    take_states(r);
  }

 private:
  void take_states(eprosima::fastdds::dds::DataReader* r) {
    msg::State st;
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const int served = st.axis() < kMaxAxes ? served_of_axis_[st.axis()] : -1;
      if (served >= 0) {
        served_[static_cast<std::size_t>(served)].driver->on_state(from_wire(st), writer_prefix(info), monotonic_ns());
      } else if (!s_.robot || st.axis() >= s_.axes.size()) {
        driver().on_state(from_wire(st), writer_prefix(info), monotonic_ns());  // its engine rejects it: wrong_axis
      } else {
        ++other_axes_;  // a joint of the robot another controller process serves
      }
    }
  }

  // ---- the driver's ports over DDS ----
  // After every answered state when the timeline has a warm restart (the launcher keeps the last).
  void publish(const ControllerCheckpoint& c) override {
    checkpoint_.axis(runtime::kAxis);
    checkpoint_.k(c.k);
    checkpoint_.stamp_ns(monotonic_ns());
    checkpoint_.state(checkpoint_values(c.state));
    checkpoint_w_->write(checkpoint_);
  }
  // The end of the run, and a lockstep fault that will stop or kill us (session/plant_events).
  bool ended() override {
    return plant_events_.poll([this] {
      for (Served& a : served_) a.driver->exclusive([&a] { a.status->flush(); });
      status_w_.wait_acknowledged(std::chrono::seconds(2));
      if (checkpoint_w_) checkpoint_w_->wait_acknowledged(std::chrono::seconds(2));
    });
  }
  void wait(std::int64_t timeout_ns) override { plant_events_.wait(std::chrono::milliseconds(timeout_ns / 1'000'000)); }

  void finish() {
    state_r_.get()->set_listener(nullptr);
    profile_.stop();
    for (Served& a : served_) a.driver->exclusive([&a] { a.status->stop(); });
    status_w_.wait_acknowledged(std::chrono::seconds(5));
    for (Served& a : served_) {
      a.driver->exclusive([&] {
        json detail = a.engine->end_record();
        detail["status_published"] = a.status->published();
        detail["status_stalls"] = a.status->stalls();
        detail["foreign_events"] = plant_events_.foreign();
        detail["inbox_overflow"] = inbox_.overflow();
        detail["run_id"] = runtime::run_id_text(id_.run_id);
        if (s_.robot) {
          detail["axis"] = a.axis;
          detail["states_of_other_axes"] = other_axes_;
        }
        if (!scheduling_.is_null()) detail["scheduling"] = scheduling_;
        profile_.add_to(detail, s_.mode == TimingMode::realtime, opt_.profile);
        a.out->event("end", a.engine->last_k(), detail.dump());
        std::cerr << "doblab-controller: done" << (s_.robot ? " (axis " + std::to_string(a.axis) + ")" : "") << ": "
                  << detail.dump() << "\n";
      });
    }
    event_w_.wait_acknowledged(std::chrono::seconds(5));
  }

  // One joint served: its scenario (a robot's joint: axis_scenario), events, status record,
  // engine and driver.
  struct Served {
    std::uint32_t axis = 0;
    std::unique_ptr<Scenario> s;
    std::unique_ptr<AxisEventOut> out;
    std::unique_ptr<runtime::AxisEvents> events;  // a robot's: "axis" in each detail
    std::unique_ptr<runtime::BackgroundBatcher<runtime::ControllerRecord>> status;
    std::unique_ptr<runtime::ControllerEngine> engine;
    std::unique_ptr<runtime::ControllerPorts> ports;
    std::unique_ptr<runtime::ControllerDriver> driver;
  };
  Served serve(std::uint32_t axis) {
    Served a;
    a.axis = axis;
    a.s = std::make_unique<Scenario>(s_.robot ? axis_scenario(s_, axis) : s_);
    a.out = std::make_unique<AxisEventOut>(event_w_, axis, "controller");
    runtime::EventSink* events = a.out.get();
    if (s_.robot) events = (a.events = std::make_unique<runtime::AxisEvents>(*a.out, axis)).get();
    a.status = std::make_unique<runtime::BackgroundBatcher<runtime::ControllerRecord>>(
        s_.network.telemetry_batch, group_writer<msg::ControllerStatus, runtime::ControllerRecord>(status_w_, axis));
    a.engine = std::make_unique<runtime::ControllerEngine>(*a.s, *events, axis);
    a.ports = std::make_unique<runtime::ControllerPorts>(runtime::ControllerPorts{
        clock_, commands_, *a.status, checkpoint_w_ ? this : nullptr, plants_, *this, inbox_, std::cerr});
    a.driver = std::make_unique<runtime::ControllerDriver>(*a.s, *a.engine, *a.ports);
    return a;
  }
  runtime::ControllerEngine& engine() { return *served_[0].engine; }
  runtime::ControllerDriver& driver() { return *served_[0].driver; }

  const NodeOptions& opt_;
  const Scenario& s_;
  SessionIdentity id_;
  LoopProfile profile_;  // the loop thread's switches; every thread's time with --profile
  nlohmann::json scheduling_;  // before dds_: DDS threads (our listener) inherit the policy
  ArrivalInbox<msg::State, runtime::StateMsg> inbox_;  // the delayed path: stamps arrivals
  Participant dds_;
  TopicOutbox<CommandTopic> commands_;
  StatusWriter status_w_;
  EventWriter event_w_;
  PlantEvents plant_events_;
  std::unique_ptr<CheckpointWriter> checkpoint_w_;  // only with a warm restart in the timeline
  msg::Checkpoint checkpoint_;
  TrustedWriters plants_;  // used under the driver's lock (receive thread and main thread)
  MonotonicClock clock_;
  StateReader state_r_;
  std::vector<Served> served_;    // last: the listener (set in run()) uses everything above
  std::vector<int> served_of_axis_;  // axis → index in served_, −1 when not ours
  std::int64_t other_axes_ = 0;     // states of joints another process serves (receive thread)

};

}  // namespace

int main(int argc, char** argv) {
  return node_main<ControllerNode>(argc, argv, "doblab-controller",
                                   "The controller node: DOb + PD, sample-time enforcement.");
}
