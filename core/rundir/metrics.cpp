#include "core/rundir/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/dominant_mode.hpp"
#include "core/loop/sample_check.hpp"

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

// The prediction of the linear analysis (docs/design.md §6); `angle` = arg of the dominant pole (0
// outside the analysis' range: observation only).
Summary predict(const Scenario& s, double& angle) {
  Summary out;
  angle = 0.0;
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
    out.predicted_outside_model = analysis::outside_linear_model(s);
    angle = std::arg(mode.pole);
  } catch (const std::invalid_argument&) {
    // outside the analysis' range: observation only
  }
  return out;
}

// The run's observation from its signals': the worst class, ties to the largest rate.
void observe(Summary& out, bool diverged) {
  const SignalGrowth* worst = nullptr;
  for (const auto& sg : out.observed_signals) {
    const int r = class_rank(sg.growth.classification), w = worst ? class_rank(worst->growth.classification) : -1;
    const double rate = sg.growth.rate.value_or(-std::numeric_limits<double>::infinity());
    if (r > w || (r == w && rate > worst->growth.rate.value_or(-std::numeric_limits<double>::infinity()))) worst = &sg;
  }
  if (worst && class_rank(worst->growth.classification) > 0) {
    out.observed = worst->growth;
    out.observed_signal = worst->signal;
  }
  if (diverged) out.observed.classification = "diverged";
}

}  // namespace

std::string persistent_excitation(const Scenario& s) {
  std::string out;
  auto add = [&](bool on, const char* what) {
    if (on) out += (out.empty() ? "" : ", ") + std::string(what);
  };
  const auto& ref = s.controller.reference;
  const auto& d = s.plant.disturbance;
  add(ref.type == ReferenceType::sine && ref.amplitude != 0.0, "sine reference");
  add(ref.type == ReferenceType::chirp && ref.amplitude != 0.0, "chirp reference");
  add(d.sine.amplitude != 0.0 && d.sine.frequency != 0.0, "sine load");
  add(d.multisine.active(), "multisine load");
  add(s.plant.sensor.velocity_noise_std > 0.0, "velocity noise");
  return out;
}

RunMetrics::RunMetrics(const Scenario& s) : s_(s), error_(0.0), current_(0.0), tau_hat_(0.0) {
  last_.k = -1;
  double angle = 0.0;
  predicted_ = predict(s, angle);
  error_ = current_ = tau_hat_ = EnvelopeTracker(angle);
  const auto& ref = s.controller.reference;
  step_like_ = ref.type == ReferenceType::step || ref.type == ReferenceType::smooth_step;
  size_ = ref.amplitude - s.plant.initial_position;
  // Window [t0, first load step after t0): a load step is a disturbance response, not the
  // reference step's overshoot or settling.
  load_end_ = std::numeric_limits<double>::infinity();
  for (const auto& l : s.plant.disturbance.load_steps) {
    if (l.time > ref.time && l.torque != 0.0) load_end_ = std::min(load_end_, l.time);
  }
}

void RunMetrics::add(const TrajectoryRow& r) {
  const bool first = last_.k < 0;
  const double d_current = r.current - last_.current, d_tau_hat = r.tau_dis_hat - last_.tau_dis_hat;
  ++n_;
  last_ = r;
  const double e = r.q_ref - r.q;
  sq_ += e * e;
  max_abs_q_ = std::max(max_abs_q_, std::abs(r.q));
  max_abs_current_ = std::max(max_abs_current_, std::abs(r.current));
  // The linear loop ends at the current limit, and where the engines stop closing the loop:
  // states or commands beyond the physical bounds are rejected (sample_check.hpp).
  if (linear_) {
    const auto& limit = s_.plant.current_limit;
    const bool saturated = limit && std::abs(r.current) >= *limit * (1.0 - 1e-12);
    const bool absurd = std::abs(r.q) > kAbsurdPosition || std::abs(r.qdot) > kAbsurdPosition ||
                        std::abs(r.v_meas) > kAbsurdPosition || std::abs(r.current) > kAbsurdCurrent;
    if (saturated || absurd) {
      linear_ = false;
    } else {
      error_.add(e);
      if (!first) {
        current_.add(d_current);
        tau_hat_.add(d_tau_hat);
      }
    }
  }
  if (!step_like_ || size_ == 0.0 || past_window_) return;
  const auto& ref = s_.controller.reference;
  if (r.t < ref.time) return;
  if (r.t >= load_end_) {
    past_window_ = true;
    return;
  }
  const double sign = size_ > 0 ? 1.0 : -1.0;
  peak_ = std::max(peak_, sign * (r.q - ref.amplitude));
  if (std::abs(r.q - ref.amplitude) <= 0.02 * std::abs(size_)) {
    if (!first_inside_t_) first_inside_t_ = r.t;
  } else {
    first_inside_t_.reset();
  }
}

Summary RunMetrics::summary(bool diverged, std::optional<double> t_diverge) const {
  Summary out;
  out.diverged = diverged;
  out.t_diverge = t_diverge;
  out.samples = n_;
  if (n_ == 0) return out;
  out.rms_error = std::sqrt(sq_ / static_cast<double>(n_));
  out.max_abs_q = max_abs_q_;
  out.max_abs_current = max_abs_current_;
  out.observed_signals = {{"error", error_.result()}, {"current", current_.result()}, {"tau_dis_hat", tau_hat_.result()}};
  observe(out, diverged);
  out.forced_by = persistent_excitation(s_);
  out.predicted_max_pole_modulus = predicted_.predicted_max_pole_modulus;
  out.predicted_growth_rate = predicted_.predicted_growth_rate;
  out.predicted_zeta = predicted_.predicted_zeta;
  out.predicted_omega_n = predicted_.predicted_omega_n;
  out.predicted_time_constant = predicted_.predicted_time_constant;
  out.predicted_class = predicted_.predicted_class;
  out.predicted_outside_model = predicted_.predicted_outside_model;
  if (analysis::has_linear_faults(s_.faults)) out.predicted_segments = analysis::predict_segments(s_);
  if (!step_like_ || size_ == 0.0) return out;
  if (unstable_class(out.observed.classification)) {
    out.step_metrics_withheld = diverged ? "not reported: the run diverged"
                                         : "not reported: a growing loop has no overshoot or settling time";
    return out;
  }
  const auto& ref = s_.controller.reference;
  out.step_window_start = ref.time;
  out.step_window_end = std::min(last_.t + s_.sample_time, load_end_);
  out.overshoot_pct = 100.0 * peak_ / std::abs(size_);
  if (first_inside_t_) out.settling_time_2pct = *first_inside_t_ - ref.time;
  return out;
}

Summary summarize(const Scenario& s, const std::vector<TrajectoryRow>& rows, bool diverged,
                  std::optional<double> t_diverge) {
  RunMetrics m(s);
  for (const auto& r : rows) m.add(r);
  return m.summary(diverged, t_diverge);
}

}  // namespace doblab
