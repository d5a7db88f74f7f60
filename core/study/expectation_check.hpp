// Evaluating `expect:` (core/scenario/expectations.hpp) against what a run left in its directory:
// summary.json, trajectory.csv, events.jsonl, and the per-segment prediction of the scenario.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/analysis/segments.hpp"
#include "core/base/line_reader.hpp"
#include "core/rundir/metrics.hpp"
#include "core/runtime/event_log.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab {

struct Observation {
  nlohmann::json summary;                     // summary.json (null when missing)
  std::string summary_error;                  // why it is missing or unreadable
  // The `windows` statistics, in s.expect.windows' order: observe_run() computes them while it
  // streams trajectory.csv (O(1) memory); when empty, evaluate() computes them from `rows`
  // (a trajectory already in memory).
  std::vector<std::optional<double>> window_values;
  std::vector<TrajectoryRow> rows;
  std::string trajectory_error;
  std::optional<std::map<std::string, std::int64_t>> event_counts;  // events.jsonl lines per kind
  std::string events_error;
  std::vector<analysis::SegmentPrediction> segments;
};

// Reads DIR/{summary.json,trajectory.csv,events.jsonl} (each missing or bad file noted) and
// predicts the segments of `s`. Throws LineTooLong (core/base/line_reader.hpp) for an events.jsonl
// line over kMaxEventLine bytes: not a doblab record, bad input.
// `axis`: joint i of a run of several axes, `s` that joint's scenario (its expect:): its figures
// are summary.json's axes[i], its windows over the rows of axis i, the events the run's.
Observation observe_run(const Scenario& s, const std::string& dir, std::optional<std::size_t> axis = std::nullopt);
// events.jsonl, read a line at a time -> lines per "kind" (blank lines skipped); throws
// std::runtime_error naming path:line on a bad line, LineTooLong on one over `max_line` bytes.
std::map<std::string, std::int64_t> count_events(const std::string& path,
                                                 std::size_t max_line = runtime::kMaxEventLine);

struct ExpectationResult {
  std::string expectation;  // e.g. "rms_error", "window error max_abs [0.6 s, end)", "events.watchdog_trip"
  std::string expected;     // e.g. "<= 0.01", "in [1, 1]"
  std::string observed;     // e.g. "0.00342", "missing: no events.jsonl"
  bool pass = false;
};

// One result per single check, in the order of core/scenario/expectations.hpp.
std::vector<ExpectationResult> evaluate(const Scenario& s, const Observation& o);

// The statistic `stat` of one trajectory signal over rows with k_from ≤ k < k_to, fed row by
// row; value() is nullopt when no row fell in the window.
class WindowStatistic {
 public:
  WindowStatistic(std::string signal, std::string stat, std::int64_t k_from, std::int64_t k_to);
  void add(const TrajectoryRow& r);
  std::optional<double> value() const;

 private:
  std::string signal_, stat_;
  std::int64_t k_from_, k_to_;
  std::size_t n_ = 0;
  double sum_ = 0.0, sq_ = 0.0, lo_ = 0.0, hi_ = 0.0, abs_max_ = 0.0, last_ = 0.0;
};

// The same over a whole trajectory in memory.
std::optional<double> window_statistic(const std::vector<TrajectoryRow>& rows, const std::string& signal,
                                       const std::string& stat, std::int64_t k_from, std::int64_t k_to);

}  // namespace doblab
