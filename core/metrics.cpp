#include "core/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/dominant_mode.hpp"
#include "core/sample_check.hpp"

namespace doblab {

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  p.count = static_cast<std::int64_t>(v.size());
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, i == 0 ? 0 : i - 1)];
  };
  p.p50 = rank(0.50);
  p.p90 = rank(0.90);
  p.p99 = rank(0.99);
  p.p999 = rank(0.999);
  p.max = v.back();
  double sum = 0.0;
  for (double x : v) sum += x;
  p.mean = sum / static_cast<double>(v.size());
  return p;
}

namespace {

// Observed envelope growth next to the predicted dominant mode (DESIGN.md §6).
void observe_and_predict(const Scenario& s, const std::vector<TrajectoryRow>& rows, Summary& out) {
  double angle = 0.0;
  try {
    const analysis::LoopParams p = analysis::LoopParams::from(s);
    analysis::check_analysis_range(p);
    const auto mode = analysis::dominant_mode(analysis::outer_poles(p), s.sample_time);
    out.predicted_max_pole_modulus = mode.modulus;
    out.predicted_growth_rate = mode.growth_rate;
    out.predicted_zeta = mode.zeta;
    out.predicted_omega_n = mode.omega_n;
    out.predicted_time_constant = mode.time_constant;
    out.predicted_class = mode.modulus < 1.0 - analysis::kStabilityTolerance ? "decaying" : "growing";
    angle = std::arg(mode.pole);
  } catch (const std::invalid_argument&) {
    // outside the analysis' range: observation only
  }
  std::vector<double> e(rows.size());
  std::size_t usable = rows.size();
  const auto& limit = s.plant.current_limit;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    e[i] = rows[i].q_ref - rows[i].q;
    // The linear loop ends at the current limit, and where the engines stop closing the loop:
    // states or commands beyond the physical bounds are rejected (sample_check.hpp).
    const auto& w = rows[i];
    const bool saturated = limit && std::abs(w.current) >= *limit * (1.0 - 1e-12);
    const bool absurd = std::abs(w.q) > kAbsurdPosition || std::abs(w.qdot) > kAbsurdPosition ||
                        std::abs(w.v_meas) > kAbsurdPosition || std::abs(w.current) > kAbsurdCurrent;
    if (usable == rows.size() && (saturated || absurd)) usable = i;
  }
  out.observed = envelope_growth(e, envelope_window(angle, usable), usable);
}

}  // namespace

Summary summarize(const Scenario& s, const std::vector<TrajectoryRow>& rows, bool diverged,
                  std::optional<double> t_diverge) {
  Summary out;
  out.diverged = diverged;
  out.t_diverge = t_diverge;
  out.samples = static_cast<std::int64_t>(rows.size());
  if (rows.empty()) return out;
  double sq = 0.0;
  for (const auto& r : rows) {
    const double e = r.q_ref - r.q;
    sq += e * e;
    out.max_abs_q = std::max(out.max_abs_q, std::abs(r.q));
    out.max_abs_current = std::max(out.max_abs_current, std::abs(r.current));
  }
  out.rms_error = std::sqrt(sq / static_cast<double>(rows.size()));
  observe_and_predict(s, rows, out);
  if (analysis::has_linear_faults(s.faults)) out.predicted_segments = analysis::predict_segments(s);

  const auto& ref = s.controller.reference;
  const bool step_like = ref.type == ReferenceType::step || ref.type == ReferenceType::smooth_step;
  const double size = ref.amplitude - s.plant.initial_position;
  if (!step_like || size == 0.0 || diverged) return out;
  const double sign = size > 0 ? 1.0 : -1.0;
  const double band = 0.02 * std::abs(size);
  double peak = 0.0;
  std::optional<std::size_t> first_inside;
  // Window [t0, first load step after t0): a load step is a disturbance response, not the
  // reference step's overshoot or settling.
  double window_end = rows.back().t + s.sample_time;
  for (const auto& l : s.plant.disturbance.load_steps) {
    if (l.time > ref.time && l.torque != 0.0) window_end = std::min(window_end, l.time);
  }
  out.step_window_start = ref.time;
  out.step_window_end = window_end;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].t < ref.time) continue;
    if (rows[i].t >= window_end) break;
    peak = std::max(peak, sign * (rows[i].q - ref.amplitude));
    if (std::abs(rows[i].q - ref.amplitude) <= band) {
      if (!first_inside) first_inside = i;
    } else {
      first_inside.reset();
    }
  }
  out.overshoot_pct = 100.0 * peak / std::abs(size);
  if (first_inside) out.settling_time_2pct = rows[*first_inside].t - ref.time;
  return out;
}

}  // namespace doblab
