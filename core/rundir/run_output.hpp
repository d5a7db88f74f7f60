// Run directory files (docs/design.md §6): trajectory.csv and summary.json.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/base/atomic_file.hpp"
#include "core/rundir/metrics.hpp"
#include "core/loop/sample_record.hpp"

namespace doblab {

TrajectoryRow trajectory_row(const SampleRecord& s);  // one sample's trajectory.csv row
std::vector<TrajectoryRow> trajectory_rows(const SimulationResult& r);
// Columns: k,t,q_ref,q,qdot,current,tau_dis,tau_dis_hat,current_applied,qdd_des,q_meas,v_meas
// written with `precision` significant digits (output.precision; 17, the default, round-trips
// every double, so runs can be compared bit for bit; fewer make the file smaller).
// Every write is checked and the file appears only complete (core/base/atomic_file.hpp): a failure
// throws OutputError naming the path and strerror, and leaves no partial file behind.
void write_trajectory_csv(const std::string& path, const std::vector<TrajectoryRow>& rows, int precision = 17);

const char* trajectory_csv_header();  // without the newline
// Several axes (docs/design.md §12): k,t,axis,q_ref,… (rows by k, then axis).
std::string trajectory_header_with_axis();

// One timing.csv row (realtime figures of sample k; lockstep writes zeros): the columns of
// kTimingColumns (core/rundir/columns.hpp), latencies and period errors in µs.
struct TimingRow {
  std::int64_t k = 0;
  double t = 0.0;
  double command_latency_us = 0.0, plant_period_error_us = 0.0, controller_period_error_us = 0.0, compute_us = 0.0;
  bool deadline_miss = false, watchdog = false, late = false;
  bool has_controller = true;  // controller_sample
};
const char* timing_csv_header();  // without the newline
void append_timing_line(std::string& out, const TimingRow& r);  // with its newline
bool parse_timing_line(const std::string& line, TimingRow& r);  // exactly its 10 fields
// One row with its newline, appended to `out`; `axis` after t in a run of several axes.
void append_trajectory_line(std::string& out, const TrajectoryRow& r, int precision = 17,
                            std::optional<std::size_t> axis = std::nullopt);

// The same file written row by row as a run goes (O(1) memory); commit() publishes it.
class TrajectoryCsvWriter {
 public:
  // Writes the header; `with_axis`: the axis column after t (a run of several axes).
  explicit TrajectoryCsvWriter(const std::string& path, int precision = 17, bool with_axis = false);
  void append(const TrajectoryRow& r, std::size_t axis = 0);
  void commit();
  std::int64_t rows() const { return rows_; }

 private:
  AtomicFile file_;
  int precision_;
  bool with_axis_;
  std::string line_;
  std::int64_t rows_ = 0;
};

// The column sidecars (docs/design.md §6): `trajectory.columns.json` and `timing.columns.json`,
// {"file", "precision", "columns": [{"name", "unit", "description"}…]} in the CSV's order.
nlohmann::json trajectory_columns_json(int precision, bool with_axis = false);
nlohmann::json timing_columns_json();
// trajectory.csv at the scenario's output.precision plus its sidecar, in `dir` (simulate).
void write_run_trajectory(const std::string& dir, const std::vector<TrajectoryRow>& rows, const Scenario& s);

std::vector<TrajectoryRow> read_trajectory_csv(const std::string& path);
// One trajectory.csv data row: exactly its 12 fields and nothing else (a NUL or trailing text
// makes it no row).
bool parse_trajectory_line(const std::string& line, TrajectoryRow& r);
// The same file row by row (O(1) memory): `row` is called for each in file order. Throws
// std::runtime_error naming the path on a bad header or row.
void for_each_trajectory_row(const std::string& path, const std::function<void(const TrajectoryRow&)>& row);
// The same for either layout: a single axis (axis 0) or several (the axis column).
void for_each_axis_row(const std::string& path, const std::function<void(std::size_t, const TrajectoryRow&)>& row);
// summary.json's `verdict`: the observed class against the one predicted at `against` (the
// configured or the measured loop delay), and whether they agree (classes_agree).
nlohmann::json verdict_json(const std::string& against, const std::string& predicted, const std::string& observed);
nlohmann::json summary_json(const Summary& s);
// Its inverse for what the reports print (the metrics, observation and prediction; a field
// missing or of another type stays at its default).
Summary summary_from_json(const nlohmann::json& j);
// summary.json of several axes (docs/design.md §12): each joint's summary_json (with its `axis`)
// in `axes`, the run's class the worst joint's (with its axis); one axis: its summary at the
// top as well.
nlohmann::json robot_summary_json(const Scenario& s, const std::vector<Summary>& axes);
nlohmann::json scenario_json(const Scenario& s);  // the resolved parameters that a result used
// Checked and atomic like the CSV; invalid UTF-8 in strings is replaced (U+FFFD), never a throw.
void write_json(const std::string& path, const nlohmann::json& j);
// The run's report; ends with a plausibility note when max |I| exceeds kPlausibleCurrent.
std::string human_summary(const Scenario& s, const Summary& sum);
inline constexpr double kPlausibleCurrent = 1000.0;  // A

}  // namespace doblab
