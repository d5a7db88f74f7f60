// doblab-controller: the DOb + PD controller node (DESIGN.md §3). Answers each doblab/state
// sample with a doblab/command computed by core/controller.hpp (the same step as `doblab simulate`),
// always with the nominal T_s in its filters; measures the actual arrival period, jitter, missed
// and duplicated samples, and its compute time; publishes them on doblab/controller_status.
// Lockstep: replies inside on_data_available (fastest here). Realtime with an impaired state path:
// the transport delay line holds each state until its release instant (arrival + delay).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/controller.hpp"
#include "core/link_model.hpp"
#include "core/recent_window.hpp"
#include "core/sample_check.hpp"
#include "transport/node_main.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"

using namespace doblab;
using namespace doblab::transport;
using nlohmann::json;

namespace {


constexpr std::uint32_t kAxis = 0;
constexpr std::uint8_t kFlagOverrun = 1, kFlagMissed = 2;

class ControllerNode : public eprosima::fastdds::dds::DataReaderListener {
 public:
  ControllerNode(const NodeOptions& o, const Scenario& s)
      : opt_(o),
        s_(s),
        scheduling_(realtime_scheduling_json(s, "doblab-controller")),
        cc_(ControllerConfig::from(s)),
        ts_ns_(std::llround(s.sample_time * 1e9)),
        state_link_(s.network.state_delay, s.network.loss.state, s.network.loss, 1),
        delayed_(s.mode == TimingMode::realtime &&
                 (s.network.state_delay.nominal_samples() > 0.0 || state_link_.impaired())),
        dds_(s.network.domain, s.network.profile, "doblab-controller"),
        command_w_(dds_, kCommandTopic, loop_writer_qos(s)),
        status_w_(dds_, kControllerStatusTopic, record_writer_qos()),
        event_w_(dds_, kEventTopic, record_writer_qos()),
        event_r_(dds_, kEventTopic, record_reader_qos()),
        status_(status_w_, kAxis, s.network.telemetry_batch),
        state_r_(dds_, kStateTopic, loop_reader_qos(s), this) {}

  ~ControllerNode() override { state_r_.get()->set_listener(nullptr); }

  int run() {
    const auto t = std::chrono::milliseconds(static_cast<long>(opt_.match_timeout * 1000));
    const int monitors = opt_.expect_monitor ? 1 : 0;
    // Evaluated in order, each bounded by the timeout; the first that fails is reported.
    // Our own event writer matches our event reader too: 2 = ours + the plant's.
    const char* failed = !state_r_.wait_for_match(1, t)    ? "no doblab-plant publishes doblab/state"
                         : !command_w_.wait_for_match(1, t) ? "no doblab-plant subscribed to doblab/command"
                         : !event_r_.wait_for_match(2, t)   ? "no doblab-plant publishes doblab/event"
                         : !status_w_.wait_for_match(monitors, t) ? "no doblab-monitor subscribed to doblab/controller_status"
                                                                  : nullptr;
    if (failed) {
      std::cerr << "doblab-controller: " << failed << " within " << opt_.match_timeout << " s (domain "
                << s_.network.domain << ")\n";
      return 3;
    }
    const std::int64_t silence_limit = std::max<std::int64_t>(5'000'000'000LL, 200 * ts_ns_);
    std::int64_t last_seen = monotonic_ns();
    std::int64_t seen_count = -1;
    while (!stop_requested() && !plant_ended()) {
      if (delayed_) {
        release_due();
      } else {
        event_r_.wait(std::chrono::milliseconds(20));
      }
      const std::int64_t now = monotonic_ns();
      const std::int64_t received = received_.load();
      if (received != seen_count) {
        seen_count = received;
        last_seen = now;
      } else if (now - last_seen > silence_limit) {
        std::cerr << "doblab-controller: no doblab/state for " << (now - last_seen) / 1e9
                  << " s: the plant went silent\n";
        finish();
        return 1;
      }
    }
    if (delayed_) release_due(true);
    finish();
    return stop_requested() ? 130 : 0;
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    msg::State st;
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t arrival = monotonic_ns();
      received_.fetch_add(1);
      if (!delayed_) {
        std::lock_guard<std::mutex> lock(step_mutex_);
        handle(st, arrival);
        continue;
      }
      const LinkDecision d = state_link_.next();
      std::lock_guard<std::mutex> lock(queue_mutex_);
      if (d.lost) {
        ++lost_by_model_;
        continue;
      }
      queue_.push_back({st, arrival + std::llround(d.delay_samples * static_cast<double>(ts_ns_))});
      queue_cv_.notify_one();
    }
  }

 private:
  struct Held {
    msg::State st;
    std::int64_t release_ns;
  };

  bool plant_ended() {
    msg::Event e;
    while (event_r_.take(e)) {
      if (e.source() == "plant" && e.kind() == "end") ended_ = true;
    }
    return ended_;
  }

  // Delay line: processes every held state whose release instant has come (all with `flush`).
  void release_due(bool flush = false) {
    std::unique_lock<std::mutex> lock(queue_mutex_);
    const std::int64_t horizon = monotonic_ns() + 20'000'000;
    while (true) {
      std::int64_t now = monotonic_ns();
      auto next = std::min_element(queue_.begin(), queue_.end(),
                                   [](const Held& a, const Held& b) { return a.release_ns < b.release_ns; });
      if (next == queue_.end()) {
        if (flush || now >= horizon) return;
        queue_cv_.wait_for(lock, std::chrono::nanoseconds(horizon - now));
        if (queue_.empty()) return;
        continue;
      }
      if (!flush && next->release_ns > now) {
        if (next->release_ns > horizon) return;
        lock.unlock();
        sleep_until_ns(next->release_ns);
        lock.lock();
        continue;
      }
      const Held h = *next;
      queue_.erase(next);
      lock.unlock();
      {
        std::lock_guard<std::mutex> step(step_mutex_);
        handle(h.st, h.release_ns);
      }
      lock.lock();
    }
  }

  void reject(Rejection r, std::int64_t k) {
    rejected_.add(r);
    if (rejected_.total() <= 20) {
      publish_event(event_w_, kAxis, "controller", "rejected", k,
                    json{{"reason", to_string(r)}, {"topic", kStateTopic}}.dump());
    }
  }

  void handle(const msg::State& st, std::int64_t arrival) {
    if (st.k() <= last_k_ && st.axis() == kAxis) {
      // A resend of a state already answered: answer it again, idempotently.
      if (const msg::Command* answer = recent_.find(st.k())) {
        ++duplicates_;
        msg::Command copy = *answer;
        command_w_.write(copy);
        return;
      }
    }
    const Rejection r = check_state(st.axis(), kAxis, st.k(), st.q(), st.v(), last_k_);
    if (r != Rejection::none) {
      reject(r, st.k());
      return;
    }
    msg::ControllerSample rec;
    rec.flags(0);
    if (last_k_ >= 0 && st.k() > last_k_ + 1) {
      missed_ += st.k() - last_k_ - 1;
      rec.flags(rec.flags() | kFlagMissed);
    }
    const std::int64_t t0 = monotonic_ns();
    const ControllerOutput out = controller_step(cc_, cs_, st.k(), st.q(), st.v());
    last_command_.axis(kAxis);
    last_command_.k(st.k());
    last_command_.current(out.current);
    last_command_.state_stamp_ns(st.stamp_ns());
    last_command_.stamp_ns(monotonic_ns());
    command_w_.write(last_command_);
    recent_.put(st.k(), last_command_);
    const std::int64_t compute = last_command_.stamp_ns() - t0;
    std::int64_t period_error = 0;
    if (last_arrival_ > 0) {
      period_error = (arrival - last_arrival_) / std::max<std::int64_t>(1, st.k() - last_k_) - ts_ns_;
      if (s_.mode == TimingMode::realtime) {
        jitter_sum_sq_ += static_cast<double>(period_error) * static_cast<double>(period_error);
        jitter_max_ = std::max<std::int64_t>(jitter_max_, std::llabs(period_error));
        ++jitter_n_;
      }
    }
    if (compute > ts_ns_) {
      ++overruns_;
      rec.flags(rec.flags() | kFlagOverrun);
    }
    last_arrival_ = arrival;
    last_k_ = st.k();
    ++steps_;
    rec.k(st.k());
    rec.q_ref(out.q_ref);
    rec.qdd_des(out.qdd_des);
    rec.tau_hat(out.tau_hat);
    rec.current(out.current);
    rec.compute_ns(compute);
    rec.period_error_ns(period_error);
    status_.add(rec);
  }

  void finish() {
    state_r_.get()->set_listener(nullptr);
    std::lock_guard<std::mutex> lock(step_mutex_);
    status_.flush();
    status_w_.wait_acknowledged(std::chrono::seconds(5));
    json detail{{"steps", steps_},
                {"states_received", received_.load()},
                {"status_published", status_.published()},
                {"missed_samples", missed_},
                {"duplicates", duplicates_},
                {"overruns", overruns_},
                {"states_lost_by_model", lost_by_model_},
                {"rejected_states", rejected_.total()},
                {"period_jitter_rms_ns", jitter_n_ ? std::sqrt(jitter_sum_sq_ / jitter_n_) : 0.0},
                {"period_jitter_max_ns", jitter_max_}};
    if (!scheduling_.is_null()) detail["scheduling"] = scheduling_;
    publish_event(event_w_, kAxis, "controller", "end", last_k_, detail.dump());
    event_w_.wait_acknowledged(std::chrono::seconds(5));
    std::cerr << "doblab-controller: done: " << detail.dump() << "\n";
  }

  const NodeOptions& opt_;
  const Scenario& s_;
  nlohmann::json scheduling_;  // before dds_: DDS threads (our listener) inherit the policy
  ControllerConfig cc_;
  ControllerState cs_;
  std::int64_t ts_ns_;
  LinkModel state_link_;
  bool delayed_;
  Participant dds_;
  CommandWriter command_w_;
  StatusWriter status_w_;
  EventWriter event_w_;
  EventReader event_r_;
  Batcher<msg::ControllerStatus, msg::ControllerSample, StatusWriter> status_;
  std::mutex step_mutex_;
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Held> queue_;
  msg::Command last_command_;
  RecentWindow<msg::Command> recent_;  // answers to the latest states, for resends
  std::atomic<std::int64_t> received_{0};
  std::int64_t last_k_ = -1;
  std::int64_t last_arrival_ = 0;
  std::int64_t steps_ = 0, missed_ = 0, duplicates_ = 0, overruns_ = 0, lost_by_model_ = 0;
  double jitter_sum_sq_ = 0.0;
  std::int64_t jitter_max_ = 0, jitter_n_ = 0;
  RejectionCounts rejected_;
  bool ended_ = false;
  StateReader state_r_;  // last: its listener may fire as soon as it exists
};

}  // namespace

int main(int argc, char** argv) {
  return node_main<ControllerNode>(argc, argv, "doblab-controller",
                                "The controller node: DOb + PD, sample-time enforcement.");
}
