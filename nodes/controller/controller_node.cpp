// doblab-controller: DDS ports around runtime::ControllerEngine (validation, idempotent resends,
// the step of core/loop/controller.hpp — the same as `doblab simulate`) and runtime::ControllerDriver
// (core/runtime/controller_driver.hpp: the direct and the delayed state path, the main loop).
// It joins the plant's session (same resolved scenario, else exit 2) and accepts states and the
// end of the run only from the session's plant.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/base/regular_file.hpp"
#include "core/runtime/background_batcher.hpp"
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
                       runtime::Outbox<ControllerCheckpoint>,
                       runtime::RecordSink<runtime::ControllerRecord>, runtime::PlantSignals {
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
        status_(s.network.telemetry_batch, group_writer<msg::ControllerStatus, runtime::ControllerRecord>(status_w_, runtime::kAxis)),
        plants_(dds_, "plant", id_.run_id, id_.digest),
        engine_(s, *this),
        ports_{clock_, commands_, *this, checkpoint_w_ ? this : nullptr, plants_, *this, inbox_, std::cerr},
        driver_(s, engine_, ports_),
        state_r_(dds_, StateTopic::name, StateTopic::reader_qos(s)) {}

  ~ControllerNode() override { state_r_.get()->set_listener(nullptr); }

  void event(const std::string& kind, std::int64_t k, const std::string& detail) override {
    publish_event(event_w_, runtime::kAxis, "controller", kind, k, detail);
  }

  int run() {
    if (opt_.warm_start) {  // a warm restart: the memory of the controller that crashed
      const FileText f = read_regular_file(*opt_.warm_start, 1 << 16);
      if (f.error) throw SessionError("doblab-controller: --warm-start " + *opt_.warm_start + ": " + *f.error);
      try {
        engine_.restore(checkpoint_from_text(f.text, *opt_.warm_start));
      } catch (const std::runtime_error& e) {
        throw SessionError(std::string("doblab-controller: --warm-start: ") + e.what());
      }
      std::cerr << "doblab-controller: warm start from the checkpoint of state k=" << engine_.last_k() << "\n";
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
    if (!await_ready(Readiness::in_order, ready, opt_, s_, "doblab-controller")) return 3;
    // Answer states only now: a status record published before the monitor's reader matched
    // would be lost to the record (a restarted controller starts under a running session).
    DataReaderListener* listener = driver_.delayed() ? static_cast<DataReaderListener*>(&inbox_) : this;
    state_r_.get()->set_listener(listener, eprosima::fastdds::dds::StatusMask::data_available());
    // What arrived before (the inbox, a single-producer ring, waits for the next arrival instead).
    if (!driver_.delayed()) on_data_available(state_r_.get());
    if (driver_.delayed()) loop_scheduling(s_, "doblab-controller", scheduling_);  // the answering thread
    const int rc = driver_.run();
    finish();
    return rc;
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    loop_scheduling(s_, "doblab-controller", scheduling_);  // fifo_threads: loop — the listener answers
    msg::State st;
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) driver_.on_state(from_wire(st), writer_prefix(info), monotonic_ns());
    }
  }

 private:
  // ---- the driver's ports over DDS ----
  // After every answered state when the timeline has a warm restart (the launcher keeps the last).
  void publish(const ControllerCheckpoint& c) override {
    checkpoint_.axis(runtime::kAxis);
    checkpoint_.k(c.k);
    checkpoint_.stamp_ns(monotonic_ns());
    checkpoint_.state(checkpoint_values(c.state));
    checkpoint_w_->write(checkpoint_);
  }
  void push(const runtime::ControllerRecord& r) override { status_.push(r); }  // written on its own thread
  // The end of the run, and a lockstep fault that will stop or kill us (session/plant_events).
  bool ended() override {
    return plant_events_.poll([this] {
      driver_.exclusive([this] { status_.flush(); });
      status_w_.wait_acknowledged(std::chrono::seconds(2));
      if (checkpoint_w_) checkpoint_w_->wait_acknowledged(std::chrono::seconds(2));
    });
  }
  void wait(std::int64_t timeout_ns) override { plant_events_.wait(std::chrono::milliseconds(timeout_ns / 1'000'000)); }

  void finish() {
    state_r_.get()->set_listener(nullptr);
    driver_.exclusive([this] {
      status_.stop();
      status_w_.wait_acknowledged(std::chrono::seconds(5));
      json detail = engine_.end_record();
      detail["status_published"] = status_.published();
      detail["status_stalls"] = status_.stalls();
      detail["foreign_events"] = plant_events_.foreign();
      detail["inbox_overflow"] = inbox_.overflow();
      detail["run_id"] = runtime::run_id_text(id_.run_id);
      if (!scheduling_.is_null()) detail["scheduling"] = scheduling_;
      event("end", engine_.last_k(), detail.dump());
      event_w_.wait_acknowledged(std::chrono::seconds(5));
      std::cerr << "doblab-controller: done: " << detail.dump() << "\n";
    });
  }

  const NodeOptions& opt_;
  const Scenario& s_;
  SessionIdentity id_;
  nlohmann::json scheduling_;  // before dds_: DDS threads (our listener) inherit the policy
  ArrivalInbox<msg::State, runtime::StateMsg> inbox_;  // the delayed path: stamps arrivals
  Participant dds_;
  TopicOutbox<CommandTopic> commands_;
  StatusWriter status_w_;
  EventWriter event_w_;
  PlantEvents plant_events_;
  std::unique_ptr<CheckpointWriter> checkpoint_w_;  // only with a warm restart in the timeline
  msg::Checkpoint checkpoint_;
  runtime::BackgroundBatcher<runtime::ControllerRecord> status_;
  TrustedWriters plants_;  // used under the driver's lock (receive thread and main thread)
  runtime::ControllerEngine engine_;
  MonotonicClock clock_;
  runtime::ControllerPorts ports_;
  runtime::ControllerDriver driver_;
  StateReader state_r_;  // last: its listener (set in run()) uses everything above
};

}  // namespace

int main(int argc, char** argv) {
  return node_main<ControllerNode>(argc, argv, "doblab-controller",
                                   "The controller node: DOb + PD, sample-time enforcement.");
}
