// The fault timeline cut into segments of one linear loop each: the linear
// faults — delay windows (the path's network.*_delay replaced, both paths for `both`),
// inertia_change and torque_constant_change (J_m, K_τ from k_at on, so α = J_mn·K_τ/(J_m·K_τn)
// changes) — change the loop the analysis sees; every other fault (loss, sensor, load, process)
// is nonlinear or exogenous and leaves it as it is. A segment is [k_from, k_to) between two
// consecutive boundaries (0, every linear fault's k_from and k_to, the end of the run).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/analysis/loop_memo.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::analysis {

bool is_linear_fault(FaultKind k);
bool has_linear_faults(const FaultTimeline& t);

struct TimelineSegment {
  std::int64_t k_from = 0, k_to = 0;  // samples k_from ≤ k < k_to
  double from = 0.0, to = 0.0;        // s, k·T_s
  Scenario scenario;                  // the base scenario with the faults of the segment applied
  std::vector<std::size_t> faults;    // indices in `faults:` of the linear faults in effect
};

// At least one segment (the whole run when no linear fault is in the timeline).
std::vector<TimelineSegment> timeline_segments(const Scenario& s);

struct SegmentPrediction {
  std::int64_t k_from = 0, k_to = 0;
  double from = 0.0, to = 0.0;
  double inertia = 0.0, torque_constant = 0.0;
  double alpha = 0.0, x = 0.0;
  double state_delay = 0.0, command_delay = 0.0;  // mean samples of each path (jitter's mean included)
  std::optional<double> max_pole_modulus;         // closed outer loop; nullopt outside the analysis range
  std::optional<double> growth_rate;              // ln max|p| per sample
  std::string verdict;                            // stable | unstable | outside the analysis range
  std::string note;                               // why outside the range
  std::vector<std::size_t> faults;
  double loop_delay() const { return state_delay + command_delay; }
  bool unstable() const { return verdict == "unstable"; }
};

// Per segment: max|p| of the closed outer loop (loop_model.hpp outer_poles), stable ⇔
// max|p| < 1 − kStabilityTolerance. Segments of one timeline share `memo` (loop_memo.hpp): a
// segment whose loop would exceed its budget is "outside the analysis range" with kBudgetSpent.
inline constexpr const char* kBudgetSpent =
    "not analysed: the timeline has more distinct loops (delay-weighted) than one analysis run "
    "takes (core/analysis/loop_memo.hpp); use fewer distinct fault windows or shorter delays";
SegmentPrediction predict_segment(const TimelineSegment& seg, LoopMemo<double>& memo);
std::vector<SegmentPrediction> predict_segments(const Scenario& s);

nlohmann::json segments_json(const std::vector<SegmentPrediction>& segs);
// One line for a run report: "predicted unstable from 0.80 s (x = 2.2, max|p| = 1.5, loop delay
// 0 samples)", or "predicted stable in all 3 segments (max x = 0.2, max|p| = 0.9987)".
std::string prediction_line(const std::vector<SegmentPrediction>& segs);

}  // namespace doblab::analysis
