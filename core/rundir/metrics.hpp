// Run metrics of summary.json (docs/design.md §6), from the per-sample trajectory.
//   rms_error          = sqrt(mean_k (q_ref[k] − q[k])²)
//   overshoot_pct      = 100·max(0, max_{t ≥ t0} s·(q − A)) / |A − q(0)|, s = sign(A − q(0))
//   settling_time_2pct = first t_m − t0 after which |q − A| ≤ 0.02·|A − q(0)| for all later
//                        samples (null if the last sample is outside the band)
// (step and smooth_step references only; null for sine and chirp), measured over the window
// [t0, t_w): from the reference time t0 to the first load step after t0 (the end of the run
// without one) — a load step's response is not the reference's overshoot; "settled" then means
// inside the band from t_m to t_w. The window is reported (step_window_start/end).
// Neither is reported for a run whose observed class is growing or diverged (a growing loop has
// no overshoot or settling time); step_metrics_withheld says why.
//   observed    the envelope growth (envelope_growth.hpp) of every signal the loop shows, each fitted
//               on its own over the samples before the current limit or a bound:
//                 error        e = q_ref − q
//                 current      ΔI[k] = I[k] − I[k−1]
//                 tau_dis_hat  Δτ̂[k] = τ̂[k] − τ̂[k−1]
//               (a change drops the steady value, e.g. the load the DOb holds, and shows a mode z^k
//               with the same rate). A mode can hide from e: the zero of G_P(z) at z = −1 nearly
//               cancels a DOb pole near −1, which then grows in I and τ̂ alone. The run's class
//               is the worst of the three (class_rank), `diverged` when the run diverged; its rate
//               is that signal's (the largest among equals), comparable with ln max|p|.
//               A loop excited for the whole run (sine or chirp reference, sine or multisine load,
//               velocity noise) has signals that need not decay even when it is stable: the
//               envelope includes the forced response. forced_by names the excitation, and the
//               reports print it next to the class.
//   predicted_* analysis/dominant_mode.hpp
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/analysis/segments.hpp"
#include "core/rundir/envelope_growth.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab {

struct TrajectoryRow {
  std::int64_t k = 0;
  double t = 0.0;
  double q_ref = 0.0;
  double q = 0.0;
  double qdot = 0.0;
  double current = 0.0;          // I[k] computed by the controller
  double current_applied = 0.0;  // current in effect at t_k
  double tau_dis = 0.0;
  double tau_dis_hat = 0.0;
  double qdd_des = 0.0;
  double q_meas = 0.0;
  double v_meas = 0.0;
};

struct SignalGrowth {
  std::string signal;  // error | current | tau_dis_hat
  EnvelopeGrowth growth;
};

struct Summary {
  double rms_error = 0.0;
  double max_abs_q = 0.0;
  double max_abs_current = 0.0;
  std::optional<double> overshoot_pct;
  std::optional<double> settling_time_2pct;
  std::optional<double> step_window_start;  // the window of overshoot/settling, s
  std::optional<double> step_window_end;
  bool diverged = false;
  std::optional<double> t_diverge;
  std::int64_t samples = 0;
  // Observation (above): the run's (the worst signal's fit, classified diverged when it diverged),
  // which signal it is, and every signal's own.
  EnvelopeGrowth observed;
  std::string observed_signal;  // error | current | tau_dis_hat; "" when none could be fitted
  std::vector<SignalGrowth> observed_signals;
  std::string forced_by;  // "sine reference, multisine load", … ("" for a free response)
  std::string step_metrics_withheld;  // why overshoot and settling are null ("" when measured)
  // Prediction of the linear analysis for this scenario (analysis/dominant_mode.hpp): ln max|p|
  // of the closed outer loop with the configured delay, and the dominant mode; empty when the
  // scenario is outside what the analysis handles.
  std::optional<double> predicted_max_pole_modulus;
  std::optional<double> predicted_growth_rate;
  std::optional<double> predicted_zeta;
  std::optional<double> predicted_omega_n;
  std::optional<double> predicted_time_constant;
  std::string predicted_class;  // decaying | growing (max|p| < 1 or not), "" without prediction
  std::vector<analysis::SegmentPrediction> predicted_segments;  // with linear faults only (segments.hpp)
  std::vector<std::string> predicted_outside_model;  // analysis::outside_linear_model of the scenario
};

// Order statistics of a sample (nearest-rank percentiles); all zero for an empty sample.
struct Percentiles {
  std::int64_t count = 0;
  double p50 = 0.0, p90 = 0.0, p99 = 0.0, p999 = 0.0, max = 0.0, mean = 0.0;
};
Percentiles percentiles(std::vector<double> values);

// The metrics of summary.json fed one row at a time (rows in increasing k), in bounded memory:
// sums and extrema, the step window's peak and last entry into the band, and the envelope
// observation (EnvelopeTracker: exact up to its kRawSamples, bounded beyond). `simulate` and the
// monitor both record through it. `s` must outlive it.
class RunMetrics {
 public:
  explicit RunMetrics(const Scenario& s);
  void add(const TrajectoryRow& r);
  std::int64_t samples() const { return n_; }
  const TrajectoryRow& last() const { return last_; }  // the last row added (k = −1: none)
  Summary summary(bool diverged, std::optional<double> t_diverge) const;

 private:
  const Scenario& s_;
  std::int64_t n_ = 0;
  TrajectoryRow last_;
  double sq_ = 0.0, max_abs_q_ = 0.0, max_abs_current_ = 0.0;
  // prediction (scenario only) and the envelope of the linear part of the run
  Summary predicted_;
  EnvelopeTracker error_, current_, tau_hat_;  // e, ΔI, Δτ̂
  bool linear_ = true;  // no sample has left the linear loop yet
  // step response over [ref.time, first load step after it)
  bool step_like_ = false;
  double size_ = 0.0, load_end_ = 0.0;
  bool past_window_ = false;
  double peak_ = 0.0;
  std::optional<double> first_inside_t_;
};

// What excites the loop for the whole run (above), "" when nothing does.
std::string persistent_excitation(const Scenario& s);

// summary.json's metrics of a whole trajectory: RunMetrics fed every row.
Summary summarize(const Scenario& s, const std::vector<TrajectoryRow>& rows, bool diverged,
                  std::optional<double> t_diverge);

}  // namespace doblab
