// The dashboard's data model, shared by the live feed and the run-directory reader:
//   SeriesPoint   one displayed sample (joined plant + controller values, cumulative counters);
//   series_json   columnar JSON {"k":[…],"t":[…],"q":[…],…} — one array per column, NaN → null;
//   sse_message   one Server-Sent Events message: "id: N\nevent: E\ndata: JSON\n\n";
//   pick_evenly   indices of m of n samples, evenly spaced, always including the last one;
//   decimate_m4   at most max_points of the samples for display, never hiding an extreme: per
//                 time bucket the first and the last sample and, for every signal (q_ref, q,
//                 current, current_applied, tau_dis, tau_hat, latency_us), the samples holding its
//                 minimum and its maximum (M4 for every series; the counters are cumulative, so
//                 first and last carry them); buckets halve until the rows fit (with a single
//                 bucket the ≤ 16 rows it needs are returned even beyond max_points); rows left
//                 in the budget go to evenly spaced samples, in order until it is used;
//   LatencyStats  histogram on log-spaced bins (10 per decade, 1 µs … 1 s, plus under/overflow)
//                 and nearest-rank p50/p99 and max over every value added.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace doblab::dashboard {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct SeriesPoint {
  std::int64_t k = 0;
  double t = 0.0;                // s
  double q_ref = kNaN;           // rad
  double q = kNaN;               // rad
  double current = kNaN;         // A, commanded I[k]
  double current_applied = kNaN; // A, in effect at t_k
  double tau_dis = kNaN;         // N·m
  double tau_hat = kNaN;         // N·m
  double latency_us = kNaN;      // state → command at the plant; NaN: none
  std::int64_t misses = 0;       // cumulative deadline misses up to k
  std::int64_t late = 0;         // cumulative late commands applied
  std::int64_t watchdog = 0;     // 1 while the watchdog holds the plant in its safe state
  std::int64_t lost = 0;         // cumulative telemetry samples missing (k gaps)
  std::int64_t overruns = 0;     // cumulative controller overruns
  std::int64_t ctrl_missed = 0;  // cumulative controller samples flagged "missed before"
  double arm_q1 = kNaN, arm_q2 = kNaN;  // a planar_2r arm live: both joints' q at k (the drawing)
};

// Column names, in order, as they appear in series_json; arm_q1 and arm_q2 follow them only when
// some point has them (a planar_2r arm's live page: both joints' q at each sample, for its drawing).
const std::vector<std::string>& series_columns();
nlohmann::json series_json(const std::vector<SeriesPoint>& points);

std::string sse_message(const std::string& event, const std::string& data, std::int64_t id);

std::vector<std::size_t> pick_evenly(std::size_t n, std::size_t m);
std::vector<SeriesPoint> decimate_m4(const std::vector<SeriesPoint>& pts, std::size_t max_points);

class LatencyStats {
 public:
  static constexpr int kBinsPerDecade = 10;
  static constexpr int kDecades = 6;  // 1 µs … 1 s
  void add(double us);
  std::int64_t count() const { return static_cast<std::int64_t>(values_.size()); }
  double percentile(double p) const;  // nearest rank; 0 if empty
  double max() const { return max_; }
  // {"edges_us":[…], "counts":[…], "count":N, "p50":…, "p99":…, "max":…}; counts[0] is
  // below 1 µs, counts.back() is ≥ 1 s; bin i ≥ 1 covers [edges[i-1], edges[i]).
  nlohmann::json json() const;

 private:
  std::vector<double> values_;
  std::vector<std::int64_t> bins_ = std::vector<std::int64_t>(kBinsPerDecade * kDecades + 2, 0);
  double max_ = 0.0;
};

}  // namespace doblab::dashboard
