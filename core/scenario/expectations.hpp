// `expect:` of a scenario (docs/design.md §8): what a run of the scenario must show, checked by
// `doblab check` against the run directory (summary.json, trajectory.csv, events.jsonl) and the
// per-segment prediction (analysis/segments.hpp). Every bound is inclusive: min ≤ observed ≤ max.
//
//   stable: true        not diverged and the observed class `decaying`
//   stable: false       diverged, or the observed class `growing`
//                       (a `sustained` or `unknown` envelope satisfies neither)
//   diverged, complete  summary.json's booleans
//   classification      summary.json observed.classification (decaying | sustained | growing |
//                       diverged), the worst of the loop's signals (rundir/metrics.hpp)
//   FIGURE: {min, max}  a number of summary.json (kFigures)
//   windows             a statistic of one trajectory signal over samples k_from ≤ k < k_to,
//                       k = round(t/T_s) as for faults; max_abs_error_after {t, max} and
//                       max_abs_current_between {from, to, max} are shorthands for two of them
//   events              events.jsonl lines per kind: `kind: n` (exactly) or `kind: {min, max}`
//   predicted           the per-segment prediction: stable (every segment), unstable_from (the
//                       first unstable segment's start, s, within T_s/2; null = none), segments
//                       (their number), max_x, min_x and max_pole_modulus (over the segments);
//                       workspace_stable (axes[i].expect of a robot): the joint's analysis over the
//                       workspace (core/analysis/workspace.hpp) says stable over it, or not
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace doblab {

struct Bounds {
  std::optional<double> min, max;
  bool contains(double v) const { return (!min || v >= *min) && (!max || v <= *max); }
};

// The summary.json numbers an expectation may bound: key in `expect:` -> JSON pointer.
struct FigureName {
  const char* key;
  const char* pointer;
};
inline constexpr FigureName kFigures[] = {
    {"rms_error", "/rms_error"},
    {"max_abs_q", "/max_abs_q"},
    {"max_abs_current", "/max_abs_current"},
    {"overshoot_pct", "/overshoot_pct"},
    {"settling_time_2pct", "/settling_time_2pct"},
    {"t_diverge", "/t_diverge"},
    {"samples", "/samples"},
    {"growth_rate", "/observed/growth_rate_per_sample"},
};

struct FigureExpectation {
  std::string key;  // one of kFigures
  Bounds bounds;
};

// Trajectory signals (trajectory.csv columns; `error` = q_ref − q, `measured_error` = q_ref − q_meas,
// `sensor_error` = q_meas − q)
// and statistics over a window.
inline constexpr const char* kSignals[] = {"error",  "measured_error", "sensor_error",    "q",       "q_ref",
                                           "qdot",   "q_meas",         "v_meas",          "current", "current_applied",
                                           "tau_dis", "tau_dis_hat",   "qdd_des"};
inline constexpr const char* kStats[] = {"max_abs", "max", "min", "mean", "rms", "final"};

struct WindowExpectation {
  std::string signal = "error";
  std::string stat = "max_abs";
  double from = 0.0;           // s
  std::optional<double> to;    // s; nullopt = the end of the run
  Bounds bounds;
};

struct EventExpectation {
  std::string kind;
  Bounds count;
};

struct PredictedExpectation {
  std::optional<bool> stable;
  bool has_unstable_from = false;
  std::optional<double> unstable_from;  // s; nullopt with has_unstable_from = never unstable
  std::optional<std::int64_t> segments;
  Bounds max_x, min_x, max_pole_modulus;  // over the segments
  std::optional<bool> workspace_stable;   // a robot's joint: stable over the workspace (docs/design.md §12)
  bool empty() const {
    return !stable && !workspace_stable && !has_unstable_from && !segments && !max_x.min && !max_x.max && !min_x.min && !min_x.max &&
           !max_pole_modulus.min && !max_pole_modulus.max;
  }
};

struct Expectations {
  bool present = false;  // the scenario has an `expect:` block
  std::optional<bool> stable, diverged, complete;
  std::optional<std::string> classification;
  std::vector<FigureExpectation> figures;  // in kFigures order
  std::vector<WindowExpectation> windows;
  std::vector<EventExpectation> events;    // sorted by kind
  PredictedExpectation predicted;

  std::size_t count() const;  // number of single checks
};

// `expect:` in the normalised form that read_expectations (expectation_config.hpp) reads back
// (shorthands written as windows); null when absent.
nlohmann::json expectations_json(const Expectations& e);

}  // namespace doblab
