// MonitorEngine: the monitor's recording logic without DDS (docs/design.md §3, §6). The node feeds it
// what arrives on doblab/telemetry, doblab/controller_status and doblab/event (with the trust
// verdict of the DDS side); the engine
//   validates   each sample: axis, 0 ≤ k < samples (the horizon); rejected ones are counted by
//               reason, samples from outside the session as `foreign`;
//   joins       plant sample k with controller sample k into one trajectory row (SampleJoin);
//   measures    incrementally, in bounded memory: the run metrics (RunMetrics, as `simulate`),
//               the timing percentiles (StreamingPercentiles), deadline misses;
//   dedupes     events (a restarted monitor gets the event history again) and keeps the end
//               records;
//   resumes     from the rows already on disk (restore()), appending from the next k;
//   judges      completeness: `complete` and what is missing (gaps in k, end records).
// Joined rows leave through a RowSink (the run directory's files, the live dashboard).
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/rundir/metrics.hpp"
#include "core/rundir/run_output.hpp"
#include "core/rundir/streaming_percentiles.hpp"
#include "core/runtime/controller_engine.hpp"
#include "core/runtime/miss_rate_watch.hpp"
#include "core/runtime/plant_engine.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::runtime {

// One joined sample: the trajectory row and the timing of both halves.
struct JoinedSample {
  TrajectoryRow row;
  std::int64_t command_latency_ns = -1;  // plant: state stamp → command effective; −1 none
  std::int64_t plant_period_error_ns = 0;
  std::uint8_t plant_flags = 0;          // kFlagDeadlineMiss | kFlagWatchdog | kFlagLate | …
  bool has_controller = false;           // the controller's record of this very k (else held)
  std::int64_t compute_ns = 0;
  std::int64_t controller_period_error_ns = 0;
  std::uint8_t controller_flags = 0;
};

// The k-join (one class: the record and the live dashboard use the same one). Rows leave in
// increasing k, exactly once each:
//   row k is ready when plant sample k is in and its controller half is settled: controller
//   sample k is in, or the controller has answered a later k (in-order delivery per writer: k
//   will never come), or finish(). Without its own half a row holds the last controller values
//   joined before it (as the plant holds I[k]).
//   a missing plant sample k (lost, or missed while a monitor was down) is declared a gap when
//   `patience` later plant samples are waiting, or at finish(); the row is skipped.
//   samples at or below the last row (resends, a restarted monitor's transient-local history)
//   and repeats of waiting ones are duplicates.
//   `max_wait` bounds the rows waiting for their controller half (a controller that never
//   comes back): beyond it the oldest is released with held values.
class SampleJoin {
 public:
  SampleJoin(std::int64_t patience, std::int64_t max_wait);

  void plant(const TelemetryRecord& p);
  void controller(const ControllerRecord& c);
  // Moves every ready row into `out` (appended, increasing k); `final`: settle everything.
  void release(std::vector<JoinedSample>& out, bool final = false);
  // Resume after row `last_k` (written earlier) whose controller values are held.
  void resume_after(const TrajectoryRow& last);

  std::int64_t next_k() const { return next_; }
  std::int64_t plant_duplicates() const { return plant_dup_; }
  std::int64_t controller_duplicates() const { return ctrl_dup_; }
  std::int64_t controller_late() const { return ctrl_late_; }  // arrived after its row left
  std::int64_t controller_received() const { return ctrl_received_; }
  std::int64_t plant_received() const { return plant_received_; }
  // Gaps declared so far: [first, last] ranges of k with no plant sample.
  const std::vector<std::pair<std::int64_t, std::int64_t>>& gaps() const { return gaps_; }
  std::size_t waiting() const { return plant_.size(); }
  // Every controller record received so far is in a row that has left: nothing of a controller
  // that may die is held only here (a monitor about to be killed: docs/faults.md).
  bool controller_records_released() const { return next_ > ctrl_max_k_; }

 private:
  bool settled(std::int64_t k) const;
  const std::int64_t patience_, max_wait_;
  std::map<std::int64_t, TelemetryRecord> plant_;
  std::map<std::int64_t, ControllerRecord> ctrl_;
  std::int64_t next_ = 0;
  std::int64_t ctrl_max_k_ = -1;
  bool have_held_ = false;
  ControllerOutput held_;
  std::int64_t plant_dup_ = 0, ctrl_dup_ = 0, ctrl_late_ = 0, ctrl_received_ = 0, plant_received_ = 0;
  std::vector<std::pair<std::int64_t, std::int64_t>> gaps_;
};

// One event as it came over doblab/event.
struct EventRecord {
  std::int64_t k = 0;
  std::int64_t stamp_ns = 0;
  std::string source;
  std::string kind;
  std::string detail;  // JSON text (or free text)
  std::uint32_t axis = kAxis;  // the joint it is about (docs/design.md §12)
};

class RowSink {
 public:
  virtual ~RowSink() = default;
  virtual void row(const JoinedSample& s) = 0;
  virtual void event(const nlohmann::json& line) = 0;  // one events.jsonl line
};

// What the monitor's driver (monitor_driver.hpp) records into: one axis's MonitorEngine, or a
// robot's engines, one per joint (robot_monitor.hpp).
class Recording {
 public:
  virtual ~Recording() = default;
  virtual void telemetry(std::uint32_t axis, const std::vector<TelemetryRecord>& batch, bool trusted) = 0;
  virtual void controller_status(std::uint32_t axis, const std::vector<ControllerRecord>& batch, bool trusted) = 0;
  virtual bool event(const EventRecord& e, const std::string& writer_role) = 0;
  virtual void poll(bool final = false) = 0;
  virtual bool plant_ended() const = 0;
  virtual bool controller_ended() const = 0;
  virtual bool done() const = 0;
  virtual std::int64_t rows_written() const = 0;
  virtual const TrajectoryRow& last_row() const = 0;
  virtual std::int64_t deadline_misses() const = 0;
  virtual std::optional<std::string> take_feasibility_warning() = 0;
  virtual nlohmann::json summary() const = 0;
};

class MonitorEngine : public Recording {
 public:
  // `axis`: the joint it records (docs/design.md §12; 0 for one axis): records of another are rejected.
  MonitorEngine(const Scenario& s, std::string run_id, std::string digest, RowSink& sink, std::uint32_t axis = kAxis);

  // ---- input (trusted = from the session's plant / controller writers) ----
  void telemetry(std::uint32_t axis, const std::vector<TelemetryRecord>& batch, bool trusted) override;
  void controller_status(std::uint32_t axis, const std::vector<ControllerRecord>& batch, bool trusted) override;
  // `writer_role`: the session role of the event's writer ("plant", "controller", "launcher"; ""
  // for a writer outside the session: foreign). An event must name its writer's role as its
  // source (a member speaking for another is foreign too).
  // Returns true when the event is new (it was written), false for a duplicate or a rejection.
  bool event(const EventRecord& e, const std::string& writer_role) override;
  void count_foreign() { ++foreign_; }

  // Joins what is ready and hands the rows to the sink; `final` settles everything.
  void poll(bool final = false) override;

  // ---- resume (a restarted monitor: docs/design.md §6) ----
  // The rows and timing already on disk, in k order (timing by k, may be shorter), and the
  // events.jsonl lines; the metrics are re-fed from them, the join resumes after the last row.
  using TimingRow = doblab::TimingRow;  // a timing.csv row (core/rundir/run_output.hpp)
  // Each argument is visited with for_each(f) in file order (RunRecord::resume()'s RowsOnDisk,
  // which streams the files: the rows are never all in memory); `rows` also gives size(), back().
  template <class Rows, class Timing, class Events>
  void restore(const Rows& rows, const Timing& timing, const Events& events) {
    rows.for_each([this](const TrajectoryRow& r) { metrics_.add(r); });
    restored_rows_ = static_cast<std::int64_t>(rows.size());
    timing.for_each([this](const TimingRow& t) { restore_timing(t); });
    if (!rows.empty()) join_.resume_after(rows.back());
    events.for_each([this](const nlohmann::json& line) { restore_event(line); });
  }

  // ---- state ----
  bool plant_ended() const override { return plant_end_.is_object(); }
  bool controller_ended() const override { return controller_end_.is_object(); }
  // The plant has ended and every sample it published is written (or settled as a gap).
  bool done() const override;
  std::int64_t expected_samples() const;  // from the plant's end record (else the scenario's)
  std::int64_t rows_written() const override { return metrics_.samples(); }
  // The last row written (k = −1 before the first).
  const TrajectoryRow& last_row() const override { return metrics_.last(); }
  std::int64_t deadline_misses() const override { return misses_; }
  // A realtime run missing more than 1 % of a window's deadlines, said as it happens (once per
  // window, with a suggestion: miss_rate_watch.hpp).
  std::optional<std::string> take_feasibility_warning() override { return miss_watch_.take_warning(); }
  std::int64_t foreign() const { return foreign_; }
  std::int64_t rejected(const std::string& reason) const;
  const SampleJoin& join() const { return join_; }
  const nlohmann::json& plant_end() const { return plant_end_; }
  const nlohmann::json& controller_end() const { return controller_end_; }

  // What the record lacks (empty = complete): end records, samples never received.
  nlohmann::json missing() const;
  // summary.json (docs/design.md §6): metrics, timing, end records, completeness, identity.
  nlohmann::json summary() const override;

 private:
  void reject(const std::string& reason) { ++rejected_[reason]; }
  template <class Record, class K, class Add>
  void admit(std::uint32_t axis, const std::vector<Record>& batch, bool trusted, K k_of, Add add);
  void account(const JoinedSample& j);
  void restore_timing(const TimingRow& t);
  void add_command_latency(nlohmann::json& timing) const;
  void restore_event(const nlohmann::json& line);

  const Scenario& s_;
  MissRateWatch miss_watch_{s_};  // after s_
  std::string run_id_, digest_;
  RowSink& sink_;
  std::uint32_t axis_;
  SampleJoin join_;
  std::vector<JoinedSample> ready_;
  RunMetrics metrics_;
  StreamingPercentiles latency_us_, period_err_us_, ctrl_period_err_us_, compute_us_;
  std::int64_t misses_ = 0;
  std::int64_t foreign_ = 0;
  std::map<std::string, std::int64_t> rejected_;
  std::set<std::string> seen_events_;
  std::int64_t events_duplicate_ = 0;
  std::int64_t watchdog_trips_ = 0;
  std::int64_t restored_rows_ = 0;
  nlohmann::json plant_end_, controller_end_;
};

// The key by which an event is recognised again: source, kind, k, stamp and detail.
std::string event_key(const std::string& source, const std::string& kind, std::int64_t k, std::int64_t stamp_ns,
                      const std::string& detail_dump);

}  // namespace doblab::runtime
