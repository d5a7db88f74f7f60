#include "core/study/measured_sensitivity.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/loop_model.hpp"
#include "core/model/dob.hpp"

namespace doblab::analysis {

namespace {

// The DOb's q̈_des → I path with v ≡ 0 as x[k+1] = A·x + B·u, I = C·x + D·u, x = (τ̂, I[k−1]):
// controller.cpp's I = (J_mn·q̈_des + τ̂)/K_τn after dob_estimate (linear; no current limit).
struct Feedforward {
  Eigen::Matrix2d a;
  Eigen::Vector2d b;
  Eigen::RowVector2d c;
  double d = 0.0;
};

Feedforward probe_feedforward(const DobParams& dob) {
  Feedforward f;
  auto step = [&](double tau_hat, double current_prev, double u, Eigen::Vector2d& next) {
    DobState s;
    s.tau_hat = tau_hat;
    s.current_prev = current_prev;
    const double tau = dob_estimate(dob, s, 0.0, u);
    const double i = (dob.nominal_inertia * u + tau) / dob.nominal_torque_constant;
    dob_remember_current(s, i);
    next = Eigen::Vector2d(s.tau_hat, s.current_prev);
    return i;
  };
  Eigen::Vector2d next;
  f.c(0) = step(1.0, 0.0, 0.0, next);
  f.a.col(0) = next;
  f.c(1) = step(0.0, 1.0, 0.0, next);
  f.a.col(1) = next;
  f.d = step(0.0, 0.0, 1.0, next);
  f.b = next;
  return f;
}

double max_abs(const std::vector<Complex>& v) {
  double m = 0.0;
  for (const auto& c : v) m = std::max(m, std::abs(c));
  return m;
}

MeasuredPeak largest(const std::vector<MeasuredPoint>& pts, Complex MeasuredPoint::*field) {
  MeasuredPeak p;
  for (const auto& x : pts) {
    if (std::abs(x.*field) > p.value) p = MeasuredPeak{std::abs(x.*field), x.theta};
  }
  return p;
}

}  // namespace

Complex dob_feedforward(const DobParams& dob, double theta) {
  const Feedforward f = probe_feedforward(dob);
  const Complex z = std::polar(1.0, theta);
  const Eigen::Matrix2cd m = z * Eigen::Matrix2cd::Identity() - f.a.cast<Complex>();
  const Eigen::Vector2cd x = m.partialPivLu().solve(f.b.cast<Complex>());
  return (f.c.cast<Complex>() * x)(0) + f.d;
}

Complex interval_delay(double delay_samples, double theta) {
  const double whole = std::floor(delay_samples);
  const double f = delay_samples - whole;
  return std::polar(1.0, -theta * whole) * ((1.0 - f) + f * std::polar(1.0, -theta));
}

std::vector<Complex> tone_coefficients(const std::vector<double>& x, std::int64_t first, std::int64_t periods,
                                       std::int64_t period_samples, const std::vector<int>& harmonics) {
  const std::int64_t n = period_samples;
  if (first < 0 || periods < 1 || n < 1 || first + periods * n > static_cast<std::int64_t>(x.size())) {
    throw std::invalid_argument("tone_coefficients: window outside the signal");
  }
  // fold[r] = Σ_p x[first + p·N + r], indexed by the absolute phase (first + r) mod N.
  std::vector<double> fold(static_cast<std::size_t>(n), 0.0);
  for (std::int64_t p = 0; p < periods; ++p) {
    const std::int64_t base = first + p * n;
    for (std::int64_t r = 0; r < n; ++r) fold[static_cast<std::size_t>((first + r) % n)] += x[static_cast<std::size_t>(base + r)];
  }
  std::vector<Complex> out;
  out.reserve(harmonics.size());
  for (int m : harmonics) {
    Complex sum = 0.0;
    for (std::int64_t r = 0; r < n; ++r) {
      // (m·r) mod N keeps the angle exact for long periods.
      const auto mr = static_cast<double>((static_cast<std::int64_t>(m) * r) % n);
      sum += fold[static_cast<std::size_t>(r)] * std::polar(1.0, -2.0 * std::numbers::pi * mr / static_cast<double>(n));
    }
    out.push_back(sum);
  }
  return out;
}

namespace {

// The largest relative error per quantity; exact only when each is within kExactTolerance.
void check_errors(MeasuredSensitivity& out) {
  auto rel = [](Complex m, Complex p) { return std::abs(m - p) / std::abs(p); };
  auto& e = out.errors;
  for (const auto& p : out.points) {
    e.s_i = std::max(e.s_i, rel(p.s_i, p.s_i_pred));
    e.t_i = std::max(e.t_i, rel(p.t_i, p.t_i_pred));
    e.s_o = std::max(e.s_o, rel(p.s_o, p.s_o_pred));
    e.s_in = std::max(e.s_in, rel(p.s_in, p.s_in_pred));
  }
  const double worst = std::max({e.s_i, e.t_i, e.s_o, e.s_in});
  if (worst <= kExactTolerance || out.points.empty()) return;
  char b[200];
  std::snprintf(b, sizeof b, "measured off the prediction by more than %.0e: S_i %.3g, T_i %.3g, S_o %.3g, S_in %.3g",
                kExactTolerance, e.s_i, e.t_i, e.s_o, e.s_in);
  out.notes.push_back(b);
  out.exact = false;
}

}  // namespace

MeasuredSensitivity measure_sensitivity(const Scenario& run, const Scenario& predict, const RunSignals& sig,
                                        std::optional<std::int64_t> settle_samples) {
  const MultisineLoad& ms = run.plant.disturbance.multisine;
  if (!ms.active()) {
    throw std::invalid_argument(
        "the run has no multisine load (plant.disturbance.multisine with amplitude > 0): nothing excites the "
        "loop at known frequencies");
  }
  const std::size_t rows = sig.tau_dis.size();
  if (sig.qdot.size() != rows || sig.current.size() != rows || sig.qdd_des.size() != rows) {
    throw std::invalid_argument("the signals have different lengths");
  }
  const double ts = run.sample_time;
  const std::int64_t n = ms.period_samples;

  MeasuredSensitivity out;
  out.period_samples = n;
  // Settling: the slowest mode of the loop that carries the response must decay 1e-9×.
  const LoopParams run_loop = LoopParams::from(run);
  const bool outer_open = run.controller.kp == 0.0 && run.controller.kd == 0.0;
  const double rho = max_modulus(outer_open ? inner_poles(run_loop) : outer_poles(run_loop));
  out.settle_modulus = rho;
  if (!(rho < 1.0 - kStabilityTolerance)) {
    throw std::invalid_argument("the run's loop is predicted unstable (max|p| = " + std::to_string(rho) +
                                "): there is no steady state whose sensitivity could be measured");
  }
  if (settle_samples) {
    out.settle_samples = std::max<std::int64_t>(0, *settle_samples);
  } else {
    out.settle_samples = rho > 1e-12 ? static_cast<std::int64_t>(std::ceil(std::log(1e-9) / std::log(rho))) : 1;
  }
  const auto start = static_cast<std::int64_t>(std::ceil(ms.start / ts - 1e-9));
  const std::int64_t from = start + out.settle_samples;
  // ū[k] needs q̇[k+1]: the window ends one row before the last.
  const std::int64_t usable = static_cast<std::int64_t>(rows) - 1 - from;
  if (usable < n) {
    const double need = (static_cast<double>(from + n + 1)) * ts;
    throw std::invalid_argument("the run is too short: the multisine starts at sample " + std::to_string(start) +
                                ", the loop settles in " + std::to_string(out.settle_samples) +
                                " samples (max|p| = " + std::to_string(rho) + ") and one period is " +
                                std::to_string(n) + " samples; needs a duration of at least " + std::to_string(need) +
                                " s, the record has " + std::to_string(rows) + " rows");
  }
  out.periods = usable / n;
  out.first_sample = static_cast<std::int64_t>(rows) - 1 - out.periods * n;

  const double b = run.plant.disturbance.friction.viscous;
  if (b != 0.0 && sig.q.size() != rows) throw std::invalid_argument("viscous friction needs the position signal q");
  std::vector<double> accel_torque(rows - 1);  // ū[k] = J_m·(q̇[k+1] − q̇[k])/T_s + b·(q[k+1] − q[k])/T_s
  std::vector<double> load = sig.tau_dis;      // tau_dis holds the friction at t_k too: b·q̇[k] is G_P's
  for (std::size_t k = 0; k + 1 < rows; ++k) {
    accel_torque[k] = run.plant.inertia * (sig.qdot[k + 1] - sig.qdot[k]) / ts;
    if (b != 0.0) accel_torque[k] += b * (sig.q[k + 1] - sig.q[k]) / ts;
  }
  if (b != 0.0)
    for (std::size_t k = 0; k < rows; ++k) load[k] -= b * sig.qdot[k];
  const auto& h = ms.harmonics;
  const auto td = tone_coefficients(load, out.first_sample, out.periods, n, h);
  const auto ub = tone_coefficients(accel_torque, out.first_sample, out.periods, n, h);
  const auto ic = tone_coefficients(sig.current, out.first_sample, out.periods, n, h);
  const auto qd = tone_coefficients(sig.qdd_des, out.first_sample, out.periods, n, h);

  const DobParams dob{run.controller.dob_variant, run.controller.dob_bandwidth, run.controller.nominal_inertia,
                      run.controller.nominal_torque_constant, ts};
  const double kt = run.plant.torque_constant;

  const LoopParams p = LoopParams::from(predict);
  check_analysis_range(p);
  const Response inner = loop_gain(p, LoopBreak::inner_open, plant_model(p, false));
  const Response position = loop_gain(p, LoopBreak::position, plant_model(p, true));
  const Response input = loop_gain(p, LoopBreak::plant_input, plant_model(p, true));

  const double window = static_cast<double>(out.periods * n);
  const double tiny = 1e-12 * std::max(1.0, max_abs(td));
  for (std::size_t i = 0; i < h.size(); ++i) {
    MeasuredPoint pt;
    pt.harmonic = h[i];
    pt.theta = 2.0 * std::numbers::pi * h[i] / static_cast<double>(n);
    pt.frequency_hz = pt.theta / (2.0 * std::numbers::pi * ts);
    // a real tone A·cos: its DFT coefficient is A·L/2 (A·L at Nyquist, where it is real)
    pt.load_amplitude = std::abs(td[i]) * (2 * static_cast<std::int64_t>(h[i]) == n ? 1.0 : 2.0) / window;
    if (std::abs(td[i]) <= tiny) {
      out.notes.push_back("tone " + std::to_string(h[i]) + " carries no load in the record; skipped");
      continue;
    }
    const Complex d = interval_delay(run_loop.delay_samples, pt.theta);
    const Complex f = dob_feedforward(dob, pt.theta);
    const Complex outer_part = kt * d * f * qd[i];
    const Complex r_i = td[i] - outer_part;
    pt.s_i = -ub[i] / r_i;
    pt.t_i = kt * d * (ic[i] - f * qd[i]) / r_i;
    pt.s_o = r_i / td[i];
    pt.s_in = -ub[i] / td[i];
    const Complex li = inner(pt.theta), lo = position(pt.theta), lin = input(pt.theta);
    pt.s_i_pred = 1.0 / (1.0 + li);
    pt.t_i_pred = li / (1.0 + li);
    pt.s_o_pred = 1.0 / (1.0 + lo);
    pt.s_in_pred = 1.0 / (1.0 + lin);
    out.points.push_back(pt);
  }

  const auto grid = frequency_grid(1e-6);
  out.s_i_peak_pred = sensitivity_peak(inner, grid);
  out.t_i_peak_pred = complementary_peak(inner, grid);
  out.s_o_peak_pred = sensitivity_peak(position, grid);
  out.s_in_peak_pred = sensitivity_peak(input, grid);
  out.s_i_peak = largest(out.points, &MeasuredPoint::s_i);
  out.t_i_peak = largest(out.points, &MeasuredPoint::t_i);
  out.s_o_peak = largest(out.points, &MeasuredPoint::s_o);
  out.s_in_peak = largest(out.points, &MeasuredPoint::s_in);

  // Conditions for exactness (header comment).
  auto inexact = [&](const std::string& why) {
    out.exact = false;
    out.notes.push_back(why);
  };
  const auto& dist = run.plant.disturbance;
  if (dist.friction.coulomb != 0.0) inexact("Coulomb friction is nonlinear");
  if (dist.sine.amplitude != 0.0) inexact("a sine load at a frequency that may not fall on a tone's bin");
  if (run.plant.current_limit) {
    double peak = 0.0;
    for (std::size_t k = static_cast<std::size_t>(out.first_sample); k < rows; ++k) peak = std::max(peak, std::abs(sig.current[k]));
    if (peak >= *run.plant.current_limit) inexact("the current saturates in the window");
  }
  if (run.plant.sensor.velocity_noise_std > 0.0 || run.plant.sensor.encoder_counts) inexact("sensor noise or quantisation");
  if (run.network.state_delay.jitter || run.network.command_delay.jitter) inexact("delay jitter (its mean is used)");
  if (run.network.loss.state > 0.0 || run.network.loss.command > 0.0) inexact("loss");
  if (!run.faults.empty()) out.notes.push_back("the run has faults: keep them out of the window");
  if (run.mode == TimingMode::realtime) inexact("realtime run: the latency is not the configured delay");
  const double frac = run_loop.delay_samples - std::floor(run_loop.delay_samples);
  if (frac > 0.0) {
    out.notes.push_back("fractional loop delay: S_o and the plant-input S are approximate (the load and the "
                        "delayed command switch at different instants)");
    if (run_loop.analog_filter()) inexact("fractional delay with an analog velocity filter");
  }
  for (const auto& s : dist.load_steps) {
    if (s.time >= static_cast<double>(out.first_sample) * ts) {
      out.notes.push_back("a load step at t = " + std::to_string(s.time) + " s lies in the window");
      out.exact = false;
      break;
    }
  }
  check_errors(out);
  return out;
}

}  // namespace doblab::analysis
