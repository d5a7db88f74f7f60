// doblab-plant: DDS ports around runtime::PlantEngine (core/runtime/plant_engine.hpp), which holds
// the logic. The plant owns the session: it announces it on doblab/session and runs every loop
// and record topic in the partition doblab.<run id>; commands count only from the session's
// controller (writers of live participants tagged role=controller with this run and digest).
//   lockstep: waits for every due command however long the controller takes; gives up on one
//             only when DDS says the controller is gone (lease expired), then runs on at
//             max(T_s, 1 ms) of wall time per sample so that a returning controller can recover.
//   realtime: absolute-deadline loop; commands reach the loop through a lock-free inbox and take
//             effect at their arrival instant plus the injected command-path delay.
#include <algorithm>
#include <atomic>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/delay_line.hpp"
#include "core/recent_window.hpp"
#include "core/runtime/background_batcher.hpp"
#include "core/runtime/plant_engine.hpp"
#include "core/runtime/takeover_watch.hpp"
#include "transport/arrival_inbox.hpp"
#include "transport/fault_hold.hpp"
#include "transport/node_main.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"

using namespace doblab;
using namespace doblab::transport;
using nlohmann::json;

namespace {

class PlantNode : public runtime::EventSink {
 public:
  PlantNode(const NodeOptions& o, const Scenario& s)
      : opt_(o),
        s_(s),
        id_(SessionIdentity::of(s, o.run_id.value_or(runtime::new_run_id()))),
        scheduling_(realtime_scheduling_json(s, "doblab-plant")),
        dds_(s.network.domain, s.network.profile, "doblab-plant", runtime::encode_tag(id_.tag("plant")),
             id_.partition(), credentials(s.network.security, "plant")),
        state_w_(dds_, kStateTopic, loop_writer_qos(s)),
        command_r_(dds_, kCommandTopic, command_reader_qos(s), s.mode == TimingMode::realtime ? &inbox_ : nullptr),
        telemetry_w_(dds_, kTelemetryTopic, record_writer_qos(s)),
        event_w_(dds_, kEventTopic, event_writer_qos(s)),
        faults_(dds_, s, id_),
        telemetry_(s.network.telemetry_batch, group_writer<msg::Telemetry, runtime::TelemetryRecord>(telemetry_w_, runtime::kAxis)),
        controllers_(dds_, "controller", id_.run_id, id_.digest),
        engine_(s, *this, s.mode == TimingMode::lockstep) {}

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
    announcer_->start_progress(std::chrono::milliseconds(s_.mode == TimingMode::realtime ? 2 : 20));
    event("mode", 0, json{{"mode", to_string(s_.mode)}, {"samples", s_.samples()},
                          {"run_id", runtime::run_id_text(id_.run_id)}}.dump());
    const std::int64_t t0 = monotonic_ns();
    const int rc = s_.mode == TimingMode::lockstep ? run_lockstep() : run_realtime();
    loop_seconds_ = static_cast<double>(monotonic_ns() - t0) * 1e-9;
    finish();
    return rc;
  }

 private:
  bool match() {
    const std::int64_t end = monotonic_ns() + static_cast<std::int64_t>(opt_.match_timeout * 1e9);
    std::vector<GuidPrefix> controller, monitor, both;
    const char* failed = nullptr;
    while (true) {
      dds_.peers().members("controller", id_.run_id, id_.digest, controller);
      dds_.peers().members("monitor", id_.run_id, id_.digest, monitor);
      both = controller;
      both.insert(both.end(), monitor.begin(), monitor.end());
      // Matched with the readers of the session's own nodes, not with just any reader.
      failed = faults_.any() && !faults_.launcher_present()    ? "no doblab launcher in the session (the process "
                                                                 "faults of `faults:` are executed by `doblab run`)"
               : controller.empty()                            ? "no doblab-controller joined the session"
               : s_.controller.standby && controller.size() < 2 ? "the hot-standby doblab-controller did not join "
                                                                  "the session (controller.standby: true)"
               : opt_.expect_monitor && monitor.empty()        ? "no doblab-monitor joined the session"
               : !state_w_.matched_with(controller)            ? "no doblab-controller subscribed to doblab/state"
               : command_r_.matched() < 1                      ? "no doblab-controller publishes doblab/command"
               : !telemetry_w_.matched_with(monitor)           ? "no doblab-monitor subscribed to doblab/telemetry"
               : !event_w_.matched_with(both)                  ? "the session's nodes did not subscribe to doblab/event"
                                                               : nullptr;
      if (!failed || monotonic_ns() > end || stop_requested()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (failed) {
      std::cerr << "doblab-plant: " << failed << " within " << opt_.match_timeout << " s (domain "
                << s_.network.domain << ", session " << runtime::run_id_text(id_.run_id) << ")\n";
      return false;
    }
    // Give the remote side time to match our endpoints too before the first sample.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return true;
  }

  void publish_state(const Measurement& m, std::int64_t stamp) {
    st_.axis(runtime::kAxis);
    st_.k(engine_.k());
    st_.t_k(engine_.t());
    st_.q(m.q);
    st_.v(m.v);
    st_.stamp_ns(stamp);
    state_w_.write(st_);
  }

  // The record leaves on the batcher's thread (serialised and written there, not in the loop).
  void add_telemetry(const runtime::TelemetryRecord& r) { telemetry_.push(r); }

  // The session's progress goes out from the announcer's thread: the loop only stores k.
  // Realtime every 2 ms (the launcher times realtime faults from it); lockstep every 20 ms
  // (process faults are held for exactly, and each announcement carries the whole scenario).
  void report_progress() { announcer_->set_k(engine_.k()); }

  // Peer presence as DDS reports it; edges become events.
  bool controller_alive() {
    const bool alive = controllers_.any_alive();
    if (alive != controller_alive_) {
      controller_alive_ = alive;
      event(alive ? "peer_back" : "peer_lost", engine_.k(),
            json{{"peer", "controller"}, {"t", engine_.t()}, {"why", alive ? "rediscovered" : "lease expired or participant removed"}}.dump());
      std::cerr << "doblab-plant: controller " << (alive ? "back" : "lost (DDS lease expired)") << " at t=" << engine_.t() << " s\n";
    }
    return alive;
  }

  void drain_lockstep() {
    msg::Command c;
    eprosima::fastdds::dds::SampleInfo info;
    while (command_r_.take(c, info)) {
      const bool trusted = controllers_.trusted(info);
      if (engine_.offer({c.axis(), c.k(), c.current(), c.state_stamp_ns(), c.stamp_ns()}, trusted, monotonic_ns()) ==
          runtime::Offer::applied) {
        note_commander(writer_prefix(info));
      }
    }
  }

  // Hot standby: the participant whose commands are applied changed (ownership moved).
  void note_commander(const GuidPrefix& p) {
    if (!commanders_.applied_from(p)) return;
    event("takeover", engine_.k(),
          json{{"t", engine_.t()}, {"gap_samples", engine_.stats().longest_gap},
               {"gap_from_k", engine_.stats().longest_gap_from}}.dump());
    std::cerr << "doblab-plant: takeover: another controller's commands from t=" << engine_.t() << " s\n";
  }

  // Lockstep process faults (transport/fault_hold.hpp): simulated time holds at this sample.
  bool hold_for_process_faults() {
    report_progress();
    return faults_.hold_at(engine_.k(), hold_hooks_);
  }
  const FaultHold::Hooks hold_hooks_{
      [this](const ProcessStep& step, std::size_t index) {
        event("fault_hold", engine_.k(),
              json{{"step", index}, {"fault", step.fault}, {"action", to_string(step.action)}, {"node", step.node},
                   {"t", engine_.t()}}.dump());
      },
      [this](const std::string& node, const std::vector<GuidPrefix>& fresh) {
        return (node == "controller" ? state_w_.matched_with(fresh) : telemetry_w_.matched_with(fresh)) &&
               event_w_.matched_with(fresh);
      },
      [] { return stop_requested(); }};

  // ---- lockstep ----
  int run_lockstep() {
    // Resends also with a hot standby: its answer to a state sent before the takeover was
    // dropped by the ownership filter; it answers the resend again (idempotent).
    const bool resend = s_.network.lockstep_qos == LockstepQos::best_effort || s_.controller.standby;
    const std::int64_t lost_pace_ns = std::max<std::int64_t>(1'000'000, std::llround(s_.sample_time * 1e9));
    while (!engine_.finished() && !stop_requested()) {
      if (!hold_for_process_faults()) {
        if (stop_requested()) break;
        std::cerr << "doblab-plant: the launcher executing the fault timeline is gone (DDS): stopping at t="
                  << engine_.t() << " s\n";
        event("error", engine_.k(), json{{"why", "launcher gone during a process fault"}, {"t", engine_.t()}}.dump());
        return 4;
      }
      const runtime::PlantEngine::Sample smp = engine_.begin_sample();
      if (engine_.diverged()) {
        add_telemetry(engine_.end_interval());
        break;
      }
      if (smp.publish) {
        publish_state(smp.m, monotonic_ns());
        if (resend) recent_states_.put(st_.k(), st_);
      }
      std::int64_t backoff_ns = 2'000'000;
      while (auto awaited = engine_.awaited()) {
        drain_lockstep();
        if (engine_.awaited() != awaited) continue;
        if (stop_requested()) break;
        if (!controller_alive()) {
          engine_.peer_lost();
          sleep_until_ns(monotonic_ns() + lost_pace_ns);
          continue;
        }
        if (!command_r_.wait(std::chrono::nanoseconds(backoff_ns))) {
          drain_lockstep();
          if (engine_.awaited() != awaited) continue;
          if (resend) {
            if (const msg::State* old = recent_states_.find(*awaited)) {
              msg::State copy = *old;
              state_w_.write(copy);  // idempotent: the controller answers it again
              ++states_resent_;
            }
          }
          backoff_ns = std::min<std::int64_t>(backoff_ns * 2, 50'000'000);
        }
      }
      drain_lockstep();
      add_telemetry(engine_.end_interval());
      engine_.advance();
    }
    return stop_requested() ? 130 : 0;
  }

  // ---- realtime ----
  int run_realtime() {
    const std::int64_t ts_ns = std::llround(s_.sample_time * 1e9);
    DelayLine<runtime::PlantEngine::Arrival> command_line(s_, FaultPath::command);
    DelayLine<runtime::PlantEngine::Arrival>::Held due;
    std::vector<runtime::PlantEngine::Arrival> pending;
    pending.reserve(256);
    std::vector<Inbox::Arrival> batch;
    batch.reserve(Inbox::kCapacity);
    const std::int64_t t0 = monotonic_ns() + 20'000'000;
    std::int64_t last_deadline = t0;
    bool have_record = false;
    for (std::int64_t j = 0; !stop_requested(); ++j) {
      const std::int64_t deadline = t0 + j * ts_ns;
      sleep_until_ns(deadline);
      const std::int64_t wake = monotonic_ns();
      if (wake - deadline > ts_ns) engine_.count_overrun();
      if (j > 0) {
        // Interval j−1 = [deadline_{j−1}, deadline_j): the commands effective in it.
        inbox_.take_all(batch);
        for (const Inbox::Arrival& a : batch) {
          const msg::Command& c = a.sample;
          const bool trusted = controllers_.trusted(a.writer);
          if (command_line.admit(c.k(), {{c.axis(), c.k(), c.current(), c.state_stamp_ns(), c.stamp_ns()}, trusted, 0},
                                 a.at_ns) &&
              trusted) {
            note_commander(a.writer);
          }
        }
        // The commands effective before the interval's end, at arrival + the injected delay.
        while (command_line.pop_due(deadline, due)) {
          due.sample.effective_ns = due.release_ns;
          pending.push_back(due.sample);
        }
        last_record_ = engine_.apply_realtime(pending, last_deadline, deadline, ts_ns);
        have_record = true;
        engine_.advance();
        if (engine_.finished()) break;
      }
      last_deadline = deadline;
      const runtime::PlantEngine::Sample smp = engine_.begin_sample();
      if (!engine_.diverged()) publish_state(smp.m, deadline);
      // Bookkeeping of sample j−1 only after state j is out: it never delays the loop.
      if (have_record) add_telemetry(last_record_);
      have_record = false;
      engine_.set_period_error(wake - deadline);
      controller_alive();
      report_progress();
      if (engine_.diverged()) {
        add_telemetry(engine_.end_interval());
        break;
      }
    }
    if (have_record) add_telemetry(last_record_);
    return stop_requested() ? 130 : 0;
  }

  void finish() {
    announcer_->stop_progress();
    telemetry_.stop();
    json detail = engine_.end_record();
    detail["samples"] = telemetry_.published();
    detail["telemetry_published"] = telemetry_.published();
    detail["telemetry_stalls"] = telemetry_.stalls();
    detail["states_resent"] = states_resent_;
    detail["inbox_overflow"] = inbox_.overflow();
    detail["loop_seconds"] = loop_seconds_;
    detail["steps_per_second"] = loop_seconds_ > 0 ? static_cast<double>(telemetry_.published()) / loop_seconds_ : 0.0;
    detail["run_id"] = runtime::run_id_text(id_.run_id);
    if (!scheduling_.is_null()) detail["scheduling"] = scheduling_;
    telemetry_w_.wait_acknowledged(std::chrono::seconds(5));
    event("end", engine_.k(), detail.dump());
    event_w_.wait_acknowledged(std::chrono::seconds(5));
    if (announcer_) announcer_->progress(engine_.k(), "finished");
    std::cerr << "doblab-plant: done: " << detail.dump() << "\n";
  }

  using Inbox = ArrivalInbox<msg::Command>;

  const NodeOptions& opt_;
  const Scenario& s_;
  SessionIdentity id_;
  json scheduling_;  // before dds_: DDS threads inherit the realtime policy
  Inbox inbox_;
  Participant dds_;
  StateWriter state_w_;
  CommandReader command_r_;
  TelemetryWriter telemetry_w_;
  EventWriter event_w_;
  FaultHold faults_;
  runtime::BackgroundBatcher<runtime::TelemetryRecord> telemetry_;
  TrustedWriters controllers_;
  runtime::PlantEngine engine_;
  std::optional<SessionAnnouncer> announcer_;
  msg::State st_;
  RecentWindow<msg::State> recent_states_;  // for resends (best-effort lockstep)
  std::int64_t states_resent_ = 0;
  bool controller_alive_ = true;
  runtime::TakeoverWatch<GuidPrefix> commanders_;
  runtime::TelemetryRecord last_record_;
  double loop_seconds_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  return node_main<PlantNode>(argc, argv, "doblab-plant",
                              "The plant node: servo simulation, sensor sampling, ZoH, watchdog; owns the session.");
}
