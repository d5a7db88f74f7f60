// PlantEngine: the plant node's logic without DDS (docs/design.md §3). It wraps PlantLoop (the same
// floating-point path as `doblab simulate`) and adds what a node on a network needs:
//   validation of every command before any duplicate shortcut (sample_check.hpp), duplicate
//   filtering of answers to resends, the watchdog with recovery (watchdog.hpp), the late policy,
//   deadline bookkeeping and the per-sample telemetry record.
// Lockstep, per sample k:  begin_sample() → publish state if asked → offer() every command while
//   awaited() names one (the node waits; only peer_lost() — DDS says the controller is gone —
//   gives up on it) → end_interval() → advance(). The answer to state k is awaited in sample k
//   even when the model delays it (it takes effect later) or loses it (it is dropped): what the
//   plant and the controller do at k then depends on k alone, as in `simulate`.
// Realtime, per period:    begin_sample() → publish → apply_realtime(arrivals of the interval)
//   → advance(). A command answering state k is due in interval k + ⌊δ⌋ (δ = injected loop
//   delay in samples); its deadline is the end of that interval (t_k + δ + one period), and its
//   latency is measured to its effective instant (so it includes the injected part). Every
//   applied command's latency counts, on time or late: the sample's record carries the due
//   command's (else the last late one's, flagged late), and the end record the percentiles of
//   all of them (`command_latency_us`) with the late fraction and the on-time-only figure.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/loop/plant_loop.hpp"
#include "core/base/recent_window.hpp"
#include "core/runtime/ports.hpp"
#include "core/rundir/streaming_percentiles.hpp"
#include "core/runtime/watchdog.hpp"
#include "core/loop/sample_check.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::runtime {

struct TelemetryRecord {
  PlantRecord plant;
  std::int64_t command_latency_ns = -1;  // state stamp → command effective; −1 if none
  std::int64_t period_error_ns = 0;      // realtime: actual − nominal start of the sample
  std::uint8_t flags = 0;
};

enum class Offer { applied, duplicate, rejected, lost_by_model, ignored };

struct PlantStats {
  std::int64_t states_published = 0;
  std::int64_t commands_applied = 0;
  std::int64_t commands_lost_by_model = 0;
  std::int64_t deadline_misses = 0;  // no command applied in the interval it was due for
  std::int64_t commands_late = 0;
  std::int64_t late_discarded = 0;
  std::int64_t duplicates = 0;
  std::int64_t given_up = 0;         // awaited commands abandoned because the peer was lost
  std::int64_t overruns = 0;         // realtime: woke after the next deadline
  // The longest run of intervals without a valid command (a crash, a partition, a takeover).
  std::int64_t longest_gap = 0, longest_gap_from = -1;
  RejectionCounts rejected;
};

// summary.json's `deterministic` and `nondeterministic_reason` (null when deterministic): a
// lockstep run whose plant end record took no wall-clock decision.
nlohmann::json determinism(TimingMode mode, const nlohmann::json& plant_end);

class PlantEngine {
 public:
  // `simulated_time`: the link model decides each sample's fate in simulated time (lockstep,
  // and `simulate` in either mode); false: realtime, the network decides.
  // `axis`: the joint (docs/design.md §12; 0 for one axis): a command for another is wrong_axis.
  PlantEngine(const Scenario& s, EventSink& events, bool simulated_time, std::uint32_t axis = kAxis);
  std::uint32_t axis() const { return axis_; }

  struct Sample {
    Measurement m;
    bool publish = true;  // false: the link model loses this state (lockstep), no controller
                          // answers it (crashed/frozen, §8), or the run ended
    bool state_delivered = true;  // the state path delivers it (lockstep model)
  };
  // Samples the sensor at t_k and starts the telemetry record of sample k; the faults of the
  // timeline that start or end at k go out as events first (fault_start / fault_end, `fault`
  // for an instant).
  Sample begin_sample();
  bool finished() const { return loop_.finished(); }
  bool diverged() const { return loop_.diverged(); }
  std::int64_t k() const { return loop_.k(); }
  double t() const { return loop_.t(); }

  // ---- lockstep ----
  std::optional<std::int64_t> awaited() const { return loop_.awaited_command(); }
  // One command from the network; `trusted` = from the session's controller.
  Offer offer(const CommandMsg& c, bool trusted, std::int64_t now_ns);
  // The controller is gone (DDS lease expired / participant removed): stop waiting for the
  // awaited command; it counts as missing for the watchdog.
  void peer_lost();
  // Closes interval k: watchdog and flags; returns the telemetry record of sample k.
  const TelemetryRecord& end_interval();

  // ---- realtime ----
  struct Arrival {
    CommandMsg command;
    bool trusted = true;
    std::int64_t effective_ns = 0;  // arrival + injected command-path delay
  };
  // Applies the arrivals effective before `end_ns` inside [start_ns, end_ns) (sorted in place,
  // applied ones removed) and closes the interval; returns its telemetry record.
  const TelemetryRecord& apply_realtime(std::vector<Arrival>& pending, std::int64_t start_ns, std::int64_t end_ns,
                                        std::int64_t period_ns);
  void set_period_error(std::int64_t ns) { rec_.period_error_ns = ns; }
  void count_overrun() { ++stats_.overruns; }

  void advance() { loop_.advance(); }
  // A joint of a coupled plant: its pieces of the interval, then the state the coupled
  // integration reached (PlantLoop::take_pieces, advance_to).
  const std::vector<ZohPiece>& take_pieces() { return loop_.take_pieces(); }
  void advance_to(const PlantState& next) { loop_.advance_to(next); }

  const PlantStats& stats() const { return stats_; }
  const Watchdog& watchdog() const { return watchdog_; }
  // False once any interval ran without the command the model said was due (peer lost): the
  // result then depends on wall-clock timing, not only on the scenario (end_record() says why).
  bool deterministic() const { return deterministic_; }
  // A decision outside the engine that depended on wall time (a process fault executed without
  // the confirmation it waited for): the run is no longer deterministic, `reason` says why.
  void wall_clock_decision(const std::string& reason);
  nlohmann::json end_record() const;
  const PlantLoop& loop() const { return loop_; }

 private:
  void reject(Rejection r, std::int64_t k);
  void close_interval(bool valid);
  void announce_faults();

  const Scenario& s_;
  EventSink& events_;
  PlantLoop loop_;
  Watchdog watchdog_;
  PlantStats stats_;
  StreamingPercentiles applied_latency_us_, on_time_latency_us_;  // realtime: every applied command, the due ones
  TelemetryRecord rec_;
  RecentWindow<double> answered_window_;  // k → current received, to recognise answers to resends
  std::int64_t last_applied_k_ = -1;
  std::int64_t horizon_;
  std::int64_t loop_delay_whole_ = 0;  // realtime: ⌊injected loop delay⌋ in samples
  bool applied_ = false;                // a valid command arrived for this interval
  bool deterministic_ = true;
  std::string nondeterministic_reason_;  // the first wall-clock decision
  bool simulated_time_;
  std::uint32_t axis_;
  std::int64_t gap_ = 0;  // intervals without a valid command, so far
  struct FaultMark {
    std::int64_t k;
    std::size_t fault;
    const char* event;
  };
  std::vector<FaultMark> fault_marks_;  // sorted by k
  std::size_t mark_cursor_ = 0;
};

}  // namespace doblab::runtime
