// doblab-plant: the servo plant node (DESIGN.md §3). Samples the sensor at t_k, publishes
// doblab/state, applies doblab/command under a zero-order hold, integrates the plant, keeps the
// watchdog, and publishes per-sample truth on doblab/telemetry.
//   lockstep: simulated time advances when every command the link model says is due has arrived
//             (core/plant_loop.hpp, the same code as `doblab simulate`).
//   realtime: absolute-deadline loop on CLOCK_MONOTONIC; a command takes effect at its arrival
//             instant inside the ZoH interval (plus the injected command-path delay).
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/link_model.hpp"
#include "core/plant_loop.hpp"
#include "core/recent_window.hpp"
#include "core/sample_check.hpp"
#include "transport/arrival_inbox.hpp"
#include "transport/node_main.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"

using namespace doblab;
using namespace doblab::transport;
using nlohmann::json;

namespace {


constexpr std::uint32_t kAxis = 0;
constexpr std::uint8_t kFlagDeadlineMiss = 1, kFlagWatchdog = 2, kFlagLate = 4;

// Shared 8-byte file the launcher polls for the current sample index (for --kill NAME@TIME).
class ProgressFile {
 public:
  explicit ProgressFile(const std::optional<std::string>& path) {
    if (!path) return;
    const int fd = ::open(path->c_str(), O_RDWR | O_CREAT, 0644);
    if (fd < 0) return;
    if (::ftruncate(fd, sizeof(std::int64_t)) == 0) {
      void* p = ::mmap(nullptr, sizeof(std::int64_t), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
      if (p != MAP_FAILED) k_ = static_cast<std::atomic<std::int64_t>*>(p);
    }
    ::close(fd);
  }
  ~ProgressFile() {
    if (k_) ::munmap(k_, sizeof(std::int64_t));
  }
  void set(std::int64_t k) {
    if (k_) k_->store(k, std::memory_order_relaxed);
  }

 private:
  std::atomic<std::int64_t>* k_ = nullptr;
};

struct Stats {
  std::int64_t states_published = 0;
  std::int64_t commands_applied = 0;
  std::int64_t commands_lost_by_model = 0;
  std::int64_t commands_missed = 0;  // deadline misses: not applied in the interval they answer
  std::int64_t commands_late = 0;
  std::int64_t late_discarded = 0;
  std::int64_t watchdog_trips = 0;
  std::int64_t overruns = 0;  // realtime: woke after the next deadline
  std::int64_t states_resent = 0;
  std::int64_t duplicates = 0;  // answers to resends, ignored
  RejectionCounts rejected;
};

class PlantNode {
 public:
  PlantNode(const NodeOptions& o, const Scenario& s)
      : opt_(o),
        s_(s),
        scheduling_(realtime_scheduling_json(s, "doblab-plant")),
        dds_(s.network.domain, s.network.profile, "doblab-plant"),
        state_w_(dds_, kStateTopic, loop_writer_qos(s)),
        command_r_(dds_, kCommandTopic, loop_reader_qos(s),
                   s.mode == TimingMode::realtime ? &inbox_ : nullptr),
        telemetry_w_(dds_, kTelemetryTopic, record_writer_qos()),
        event_w_(dds_, kEventTopic, record_writer_qos()),
        telemetry_(telemetry_w_, kAxis, s.network.telemetry_batch),
        loop_(s),
        progress_(o.progress_file) {}

  int run() {
    if (!match()) return 3;
    publish_event(event_w_, kAxis, "plant", "mode", 0,
                  json{{"mode", to_string(s_.mode)}, {"samples", s_.samples()}}.dump());
    const std::int64_t t0 = monotonic_ns();
    const int rc = s_.mode == TimingMode::lockstep ? run_lockstep() : run_realtime();
    loop_seconds_ = static_cast<double>(monotonic_ns() - t0) * 1e-9;
    finish();
    return rc;
  }

 private:
  bool match() {
    const auto t = std::chrono::milliseconds(static_cast<long>(opt_.match_timeout * 1000));
    const int monitors = opt_.expect_monitor ? 1 : 0;
    // Evaluated in order, each bounded by the timeout; the first that fails is reported.
    const char* failed = !state_w_.wait_for_match(1, t)       ? "no doblab-controller subscribed to doblab/state"
                         : !command_r_.wait_for_match(1, t)   ? "no doblab-controller publishes doblab/command"
                         : !telemetry_w_.wait_for_match(monitors, t) ? "no doblab-monitor subscribed to doblab/telemetry"
                         : !event_w_.wait_for_match(monitors, t)     ? "no doblab-monitor subscribed to doblab/event"
                                                                     : nullptr;
    if (failed) {
      std::cerr << "doblab-plant: " << failed << " within " << opt_.match_timeout << " s (domain "
                << s_.network.domain << ")\n";
      return false;
    }
    // Give the remote side time to match our endpoints too before the first sample.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return true;
  }

  // Idempotent resend of state k (best-effort lockstep), if it is still in the recent window.
  void resend_state(std::int64_t k) {
    const msg::State* st = recent_states_.find(k);
    if (!st) return;
    msg::State copy = *st;
    state_w_.write(copy);
    ++stats_.states_resent;
  }

  void publish_state(const Measurement& m, std::int64_t stamp) {
    msg::State st;
    st.axis(kAxis);
    st.k(loop_.k());
    st.t_k(loop_.t());
    st.q(m.q);
    st.v(m.v);
    st.stamp_ns(stamp);
    state_w_.write(st);
    ++stats_.states_published;
    if (s_.mode == TimingMode::lockstep && s_.network.lockstep_qos == LockstepQos::best_effort) {
      recent_states_.put(st.k(), st);
    }
  }

  msg::PlantSample truth(const PlantRecord& r) const {
    msg::PlantSample p;
    p.k(r.k);
    p.t(r.t);
    p.q(r.q);
    p.qdot(r.qdot);
    p.q_meas(r.q_meas);
    p.v_meas(r.v_meas);
    p.current_applied(r.current_applied);
    p.tau_dis(r.tau_dis);
    p.command_latency_ns(-1);
    p.period_error_ns(0);
    p.flags(0);
    return p;
  }

  // Watchdog bookkeeping after one interval: `valid` = a valid command was applied in it.
  void watchdog(bool valid, std::int64_t k) {
    if (valid) {
      missing_ = 0;
      if (tripped_) {
        tripped_ = false;
        publish_event(event_w_, kAxis, "plant", "watchdog_recover", k, "commands returned");
      }
      return;
    }
    if (++missing_ >= s_.plant.watchdog_samples && !tripped_) {
      tripped_ = true;
      ++stats_.watchdog_trips;
      loop_.safe_state();
      publish_event(event_w_, kAxis, "plant", "watchdog_trip", k,
                    json{{"missing_samples", missing_}, {"t", loop_.t()}}.dump());
      std::cerr << "doblab-plant: watchdog: no valid command for " << missing_ << " samples at t=" << loop_.t()
                << " s; current set to 0\n";
    }
  }

  // ---- lockstep ----
  // Takes every command that has arrived and hands the valid ones to the plant loop; sets
  // `latency_for_k` when the answer to state `current_k` is among them.
  void drain_lockstep(std::int64_t& latency_for_k, std::int64_t current_k) {
    msg::Command c;
    while (command_r_.take(c)) {
      if (is_duplicate(c)) continue;
      const Rejection r =
          check_command(c.axis(), kAxis, c.k(), c.current(), last_applied_k_, loop_.k());
      if (r != Rejection::none) {
        reject(r, c.k());
        continue;
      }
      switch (loop_.command(c.k(), c.current())) {
        case CommandOutcome::applied:
          ++stats_.commands_applied;
          last_applied_k_ = c.k();
          remember_applied(c);
          applied_this_interval_ = true;
          if (c.k() == current_k) latency_for_k = monotonic_ns() - c.state_stamp_ns();
          break;
        case CommandOutcome::lost_by_model:
          ++stats_.commands_lost_by_model;
          break;
        case CommandOutcome::unexpected:
          reject(Rejection::stale, c.k());
          break;
      }
    }
  }

  // A second answer to a resent state: the same k and current as a command already applied.
  bool is_duplicate(const msg::Command& c) {
    const double* applied = recent_applied_.find(c.k());
    if (!applied || c.axis() != kAxis || *applied != c.current()) return false;
    ++stats_.duplicates;
    return true;
  }
  void remember_applied(const msg::Command& c) {
    recent_applied_.put(c.k(), c.current());
  }

  void reject(Rejection r, std::int64_t k) {
    stats_.rejected.add(r);
    if (stats_.rejected.total() <= 20) {
      publish_event(event_w_, kAxis, "plant", "rejected", k, json{{"reason", to_string(r)}, {"topic", kCommandTopic}}.dump());
    }
  }

  int run_lockstep() {
    // Wall-clock bound for one awaited command before it counts as missing; with best-effort
    // topics the state is resent every `slice` meanwhile (the controller answers a resend
    // idempotently).
    const std::int64_t give_up_after = 100'000'000;
    const bool resend = s_.network.lockstep_qos == LockstepQos::best_effort;
    const auto slice = resend ? std::chrono::milliseconds(2) : std::chrono::milliseconds(100);
    while (!loop_.finished() && !stop_requested()) {
      progress_.set(loop_.k());
      const Measurement m = loop_.sample();
      msg::PlantSample rec = truth(loop_.record());
      if (loop_.diverged()) {
        telemetry_.add(rec);
        break;
      }
      const SampleFate f = loop_.fate();
      if (f.state_delivered) publish_state(m, monotonic_ns());
      std::int64_t latency = -1;
      applied_this_interval_ = false;
      bool expected = false;
      std::optional<std::int64_t> waiting_for;
      std::int64_t give_up_at = 0;
      while (auto awaited = loop_.awaited_command()) {
        expected = true;
        drain_lockstep(latency, loop_.k());
        if (loop_.awaited_command() != awaited) continue;
        if (awaited != waiting_for) {
          waiting_for = awaited;
          give_up_at = monotonic_ns() + give_up_after;
        }
        if (tripped_ || stop_requested()) {
          loop_.abandon_awaited();
          ++stats_.commands_missed;
          rec.flags(rec.flags() | kFlagDeadlineMiss);
          continue;
        }
        if (!command_r_.wait(slice)) {
          drain_lockstep(latency, loop_.k());
          if (loop_.awaited_command() != awaited) continue;
          if (monotonic_ns() < give_up_at) {
            if (resend) resend_state(*awaited);
            continue;
          }
          loop_.abandon_awaited();
          ++stats_.commands_missed;
          rec.flags(rec.flags() | kFlagDeadlineMiss);
        }
      }
      drain_lockstep(latency, loop_.k());
      rec.command_latency_ns(latency);
      // Intervals in which no command was due (loop delay, model loss) leave the watchdog alone.
      if (expected || applied_this_interval_) watchdog(applied_this_interval_, loop_.k());
      if (tripped_) rec.flags(rec.flags() | kFlagWatchdog);
      telemetry_.add(rec);
      loop_.advance();
    }
    return stop_requested() ? 130 : 0;
  }

  // ---- realtime ----
  // Arrival instants are stamped in the DDS receive thread; at_ns later also carries the
  // injected command-path delay.
  using Inbox = ArrivalInbox<msg::Command>;
  using Arrival = Inbox::Arrival;

  int run_realtime() {
    const std::int64_t ts_ns = std::llround(s_.sample_time * 1e9);
    LinkModel command_link(s_.network.command_delay, s_.network.loss.command, s_.network.loss, 2);
    std::vector<Arrival> pending;
    std::vector<Arrival> batch;
    const std::int64_t t0 = monotonic_ns() + 20'000'000;
    std::int64_t last_deadline = t0;
    msg::PlantSample rec;
    for (std::int64_t j = 0; !stop_requested(); ++j) {
      const std::int64_t deadline = t0 + j * ts_ns;
      sleep_until_ns(deadline);
      const std::int64_t wake = monotonic_ns();
      if (wake - deadline > ts_ns) ++stats_.overruns;
      if (j > 0) {
        // Interval j−1 = [deadline_{j−1}, deadline_j): apply the commands that arrived in it.
        inbox_.take_all(batch);
        for (const Arrival& a : batch) {
          const LinkDecision d = command_link.next();
          if (d.lost) {
            ++stats_.commands_lost_by_model;
            continue;
          }
          pending.push_back({a.sample, a.at_ns + std::llround(d.delay_samples * static_cast<double>(ts_ns))});
        }
        apply_arrivals(pending, last_deadline, deadline, ts_ns, rec);
        loop_.advance();
        if (loop_.finished()) {
          telemetry_.add(rec);
          break;
        }
      }
      last_deadline = deadline;
      progress_.set(loop_.k());
      const Measurement m = loop_.sample();
      if (!loop_.diverged()) publish_state(m, deadline);
      // Bookkeeping of sample j−1 only after state j is out: it never delays the loop.
      if (j > 0) telemetry_.add(rec);
      rec = truth(loop_.record());
      rec.period_error_ns(wake - deadline);
      if (loop_.diverged()) {
        telemetry_.add(rec);
        break;
      }
    }
    return stop_requested() ? 130 : 0;
  }

  // Applies the arrivals due before `end` at their instants inside [start, end).
  void apply_arrivals(std::vector<Arrival>& pending, std::int64_t start, std::int64_t end, std::int64_t ts_ns,
                      msg::PlantSample& rec) {
    const std::int64_t interval_k = loop_.k();
    bool applied = false;
    std::sort(pending.begin(), pending.end(), [](const Arrival& a, const Arrival& b) { return a.at_ns < b.at_ns; });
    std::size_t used = 0;
    for (; used < pending.size() && pending[used].at_ns < end; ++used) {
      const msg::Command& c = pending[used].sample;
      const Rejection r = check_command(c.axis(), kAxis, c.k(), c.current(), last_applied_k_, interval_k);
      if (r != Rejection::none) {
        reject(r, c.k());
        continue;
      }
      const bool late = c.k() < interval_k;
      if (late) {
        ++stats_.commands_late;
        if (s_.realtime.late_policy == LatePolicy::hold_previous) {
          ++stats_.late_discarded;
          last_applied_k_ = c.k();
          continue;
        }
        rec.flags(rec.flags() | kFlagLate);
      }
      const double fraction =
          std::clamp(static_cast<double>(pending[used].at_ns - start) / static_cast<double>(ts_ns), 0.0, 0.999999);
      loop_.command_now(c.k(), c.current(), fraction);
      last_applied_k_ = c.k();
      ++stats_.commands_applied;
      applied = true;
      if (c.k() == interval_k) rec.command_latency_ns(pending[used].at_ns - c.state_stamp_ns());
    }
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(used));
    if (rec.command_latency_ns() < 0) {
      ++stats_.commands_missed;
      rec.flags(rec.flags() | kFlagDeadlineMiss);
    }
    watchdog(applied, interval_k);
    if (tripped_) rec.flags(rec.flags() | kFlagWatchdog);
  }

  void finish() {
    telemetry_.flush();
    json detail{{"samples", telemetry_.published()},
                {"diverged", loop_.diverged()},
                {"t_diverge", loop_.diverged() ? json(loop_.t()) : json(nullptr)},
                {"states_published", stats_.states_published},
                {"states_resent", stats_.states_resent},
                {"duplicate_commands", stats_.duplicates},
                {"telemetry_published", telemetry_.published()},
                {"commands_applied", stats_.commands_applied},
                {"commands_lost_by_model", stats_.commands_lost_by_model},
                {"deadline_misses", stats_.commands_missed},
                {"commands_late", stats_.commands_late},
                {"late_discarded", stats_.late_discarded},
                {"overruns", stats_.overruns},
                {"watchdog_trips", stats_.watchdog_trips},
                {"rejected_commands", stats_.rejected.total()},
                {"stale_dropped", loop_.stale_commands()},
                {"loop_seconds", loop_seconds_},
                {"steps_per_second", loop_seconds_ > 0 ? static_cast<double>(telemetry_.published()) / loop_seconds_ : 0.0}};
    json reasons;
    for (std::size_t i = 1; i < stats_.rejected.by_reason.size(); ++i) {
      reasons[to_string(static_cast<Rejection>(i))] = stats_.rejected.by_reason[i];
    }
    detail["rejected_by_reason"] = reasons;
    if (!scheduling_.is_null()) detail["scheduling"] = scheduling_;
    telemetry_w_.wait_acknowledged(std::chrono::seconds(5));
    publish_event(event_w_, kAxis, "plant", "end", loop_.k(), detail.dump());
    event_w_.wait_acknowledged(std::chrono::seconds(5));
    std::cerr << "doblab-plant: done: " << detail.dump() << "\n";
  }

  const NodeOptions& opt_;
  const Scenario& s_;
  json scheduling_;  // before dds_: DDS threads inherit the realtime policy
  Inbox inbox_;
  Participant dds_;
  StateWriter state_w_;
  CommandReader command_r_;
  TelemetryWriter telemetry_w_;
  EventWriter event_w_;
  Batcher<msg::Telemetry, msg::PlantSample, TelemetryWriter> telemetry_;
  PlantLoop loop_;
  ProgressFile progress_;
  Stats stats_;
  double loop_seconds_ = 0.0;
  RecentWindow<msg::State> recent_states_;  // for resends (best-effort lockstep)
  RecentWindow<double> recent_applied_;      // k -> current applied, for duplicate detection
  std::int64_t last_applied_k_ = -1;
  int missing_ = 0;
  bool tripped_ = false;
  bool applied_this_interval_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  return node_main<PlantNode>(argc, argv, "doblab-plant",
                                "The plant node: servo simulation, sensor sampling, ZoH, watchdog.");
}
