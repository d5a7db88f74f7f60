// RobotMonitor: the monitor's recording of a robot (docs/design.md §12), without DDS: one
// MonitorEngine per joint (the single-axis engine, unchanged: validation, trust, k-join, metrics,
// completeness), each on the joint's decoupled loop at M_ii of the initial configuration (the
// model `simulate` predicts with), fed the records and events of its axis. A record or event
// naming an axis outside the robot goes to joint 0's engine, which rejects it (`axis`).
// The joints' rows leave in the order of `simulate`'s trajectory.csv: by k, then axis. Row k of
// the joints is written once every joint has settled k (its row, or a gap: a joint that skipped k
// writes no row for it); final settles everything. summary() is the robot's summary.json: each
// joint's monitor summary under axes[i], and the run's verdicts over all of them.
#pragma once

#include <deque>
#include <memory>
#include <vector>

#include "core/runtime/monitor_engine.hpp"
#include "core/runtime/run_record.hpp"

namespace doblab::runtime {

class RobotMonitor : public Recording {
 public:
  // `live` (optional) sees each row as it is written, with its axis (the dashboard).
  using LiveRow = std::function<void(std::size_t axis, const JoinedSample&)>;
  using LiveEvent = std::function<void(const nlohmann::json& line)>;  // each events.jsonl line written
  RobotMonitor(const Scenario& s, const std::string& run_id, const std::string& digest, RunRecord& record,
               LiveRow live = nullptr, LiveEvent live_event = nullptr);

  void telemetry(std::uint32_t axis, const std::vector<TelemetryRecord>& batch, bool trusted) override;
  void controller_status(std::uint32_t axis, const std::vector<ControllerRecord>& batch, bool trusted) override;
  bool event(const EventRecord& e, const std::string& writer_role) override;
  void poll(bool final = false) override;
  bool plant_ended() const override;
  bool controller_ended() const override;
  bool done() const override;
  std::int64_t rows_written() const override { return rows_; }
  const TrajectoryRow& last_row() const override { return engines_[0]->last_row(); }
  std::int64_t deadline_misses() const override;
  std::optional<std::string> take_feasibility_warning() override;
  nlohmann::json summary() const override;
  std::size_t axes() const { return engines_.size(); }

 private:
  class AxisQueue : public RowSink {
   public:
    AxisQueue(std::deque<JoinedSample>& q, RunRecord& record, const LiveEvent& live) : q_(q), record_(record), live_(live) {}
    void row(const JoinedSample& s) override { q_.push_back(s); }
    void event(const nlohmann::json& line) override {
      record_.event(line);
      if (live_) live_(line);
    }

   private:
    std::deque<JoinedSample>& q_;
    RunRecord& record_;
    const LiveEvent& live_;
  };
  MonitorEngine& engine_of(std::uint32_t axis) { return *engines_[axis < engines_.size() ? axis : 0]; }
  void release(bool final);

  const Scenario& s_;
  std::string run_id_, digest_;
  RunRecord& record_;
  LiveRow live_;
  LiveEvent live_event_;
  std::vector<std::unique_ptr<Scenario>> models_;
  std::vector<std::deque<JoinedSample>> queues_;
  std::vector<std::unique_ptr<AxisQueue>> sinks_;
  std::vector<std::unique_ptr<MonitorEngine>> engines_;
  std::int64_t rows_ = 0;
};

}  // namespace doblab::runtime
