#include "core/analysis/loop_model.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/analysis/delayed_loop.hpp"
#include "core/loop/controller.hpp"

namespace doblab::analysis {

double mean_delay_samples(const DelayParams& d) {
  // E[max(0, d + f + jitter)] for the jitter of link_model.hpp.
  const double nominal = d.nominal_samples();
  if (!d.jitter || !(d.jitter->scale > 0.0)) return nominal;
  const double s = d.jitter->scale;
  switch (d.jitter->distribution) {
    case JitterDistribution::uniform:
      return nominal + 0.5 * s;  // U[0, s)
    case JitterDistribution::exponential:
      return nominal + s;
    case JitterDistribution::normal: {
      // N(0, 1) clamped to ±3 (point masses at ±3), then max(0, ·): composite Simpson on [−3, 3].
      constexpr int kSteps = 600;
      const double h = 6.0 / kSteps;
      auto pdf = [](double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi); };
      auto value = [&](double x) { return std::max(0.0, nominal + s * x); };
      double sum = 0.0;
      for (int i = 0; i <= kSteps; ++i) {
        const double x = -3.0 + i * h;
        const double w = (i == 0 || i == kSteps) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        sum += w * value(x) * pdf(x);
      }
      const double tail = 0.5 * std::erfc(3.0 / std::sqrt(2.0));  // P(N > 3) = P(N < −3)
      return sum * h / 3.0 + tail * (value(3.0) + value(-3.0));
    }
  }
  return nominal;
}

LoopParams LoopParams::from(const Scenario& s) {
  LoopParams p;
  p.sample_time = s.sample_time;
  p.alpha = s.alpha();
  p.dob_bandwidth = s.controller.dob_bandwidth;
  p.dob_variant = s.controller.dob_variant;
  p.kp = s.controller.kp;
  p.kd = s.controller.kd;
  p.derivative_on = s.controller.derivative_on;
  p.velocity_bandwidth = s.plant.sensor.velocity_bandwidth;
  p.velocity_filter = s.plant.sensor.velocity_filter;
  // Jitter enters the LTI prediction with its mean (it is not LTI; its spread is ignored).
  p.delay_samples = mean_delay_samples(s.network.state_delay) + mean_delay_samples(s.network.command_delay);
  p.position_delay = SampleDelay{s.plant.sensor.position_delay.samples, s.plant.sensor.position_delay.fraction};
  p.viscous_rate = s.plant.disturbance.friction.viscous / s.plant.inertia;
  return p;
}

std::vector<std::string> outside_linear_model(const Scenario& s) {
  std::vector<std::string> out;
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return std::string(b);
  };
  const auto& sensor = s.plant.sensor;
  const auto& net = s.network;
  if (s.plant.disturbance.friction.coulomb != 0.0)
    out.push_back("Coulomb friction F_c = " + num(s.plant.disturbance.friction.coulomb) + " N·m");
  if (s.plant.current_limit) out.push_back("current limit ±" + num(*s.plant.current_limit) + " A");
  if (sensor.velocity_noise_std > 0.0) out.push_back("velocity noise σ = " + num(sensor.velocity_noise_std) + " rad/s");
  if (sensor.encoder_counts) out.push_back("encoder quantisation " + std::to_string(*sensor.encoder_counts) + " counts/rev");
  if ((net.state_delay.jitter && net.state_delay.jitter->scale > 0.0) ||
      (net.command_delay.jitter && net.command_delay.jitter->scale > 0.0))
    out.push_back("jitter spread (its mean is in the loop delay)");
  if (net.loss.state > 0.0 || net.loss.command > 0.0)
    out.push_back("loss (state " + num(net.loss.state) + ", command " + num(net.loss.command) + ")");
  return out;
}

PlantModel plant_model(const LoopParams& p, bool with_position) {
  PlantModel m;
  m.with_position = with_position;
  const int offset = with_position ? 1 : 0;  // x_p = [q?, q̇, v_f?]
  m.velocity_index = offset;
  m.size = offset + 1 + (p.analog_filter() ? 1 : 0);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m.size, m.size);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m.size);
  if (with_position) a(0, 1) = 1.0;
  a(offset, offset) = -p.viscous_rate;
  b(offset) = 1.0;
  m.measured_velocity = offset;
  if (p.analog_filter()) {
    const double gv = *p.velocity_bandwidth;
    a(offset + 1, offset) = gv;
    a(offset + 1, offset + 1) = -gv;
    m.measured_velocity = offset + 1;
  }
  m.zoh = discretise_with_delay(a, b, p.sample_time, p.delay_samples);
  if (with_position) {
    m.position_delay = p.position_delay;
    if (p.position_delay.fraction > 0.0) {
      // q(t_k + h), h = (1−f_p)·T_s, with the loop delay's switch at f·T_s (zoh_delay.hpp):
      // h ≤ f·T_s: Φ(h)·x + Γ(h)·u_old;  else Φ(h)·x + Φ(h − f·T_s)·Γ(f·T_s)·u_old + Γ(h − f·T_s)·u_new.
      const double ts = p.sample_time;
      const double h = (1.0 - p.position_delay.fraction) * ts;
      const double f = m.zoh.delay.fraction * ts;
      Eigen::MatrixXd phi_h, phi_rest;
      Eigen::VectorXd gamma_h, gamma_rest, gamma_f;
      zoh_matrices(a, b, h, phi_h, gamma_h);
      m.partial_phi = phi_h.row(0);
      if (f == 0.0) {
        m.partial_new = gamma_h(0);
      } else if (h <= f) {
        m.partial_old = gamma_h(0);
      } else {
        Eigen::MatrixXd phi_f;
        zoh_matrices(a, b, f, phi_f, gamma_f);
        zoh_matrices(a, b, h - f, phi_rest, gamma_rest);
        m.partial_old = (phi_rest * gamma_f)(0);
        m.partial_new = gamma_rest(0);
      }
    }
  }
  return m;
}

namespace {

// Controller state layout, in the units of the probe (τ̂ and I[k−1] divided by α).
struct ControllerLayout {
  bool pd = true;
  bool current_prev = false;
  bool digital_filter = false;
  int size() const { return (pd ? 1 : 0) + 2 + (current_prev ? 1 : 0) + (digital_filter ? 1 : 0); }
};

struct ControllerMatrices {
  Eigen::MatrixXd a;   // n_c × n_c
  Eigen::MatrixXd b;   // n_c × 2, inputs [q, v]
  Eigen::RowVectorXd c;
  Eigen::RowVector2d d;
  int v_prev_index = 0;
  int filter_index = -1;
};

void pack(const ControllerLayout& l, const LoopParams& p, const ControllerState& s, Eigen::VectorXd& x) {
  int i = 0;
  if (l.pd) x(i++) = p.derivative_on == DerivativeOn::error ? s.pd.e_prev : s.pd.q_prev;
  x(i++) = s.dob.v_prev;
  x(i++) = s.dob.tau_hat / p.alpha;
  if (l.current_prev) x(i++) = s.dob.current_prev / p.alpha;
  if (l.digital_filter) x(i++) = s.velocity.v_filtered;
}

ControllerState unpack(const ControllerLayout& l, const LoopParams& p, const Eigen::VectorXd& x) {
  ControllerState s;
  int i = 0;
  if (l.pd) {
    if (p.derivative_on == DerivativeOn::error) {
      s.pd.e_prev = x(i++);
    } else {
      s.pd.q_prev = x(i++);
    }
  }
  s.pd.started = true;
  s.dob.v_prev = x(i++);
  s.dob.tau_hat = x(i++) * p.alpha;
  if (l.current_prev) s.dob.current_prev = x(i++) * p.alpha;
  if (l.digital_filter) s.velocity.v_filtered = x(i++);
  return s;
}

// controller_step is linear in (state, q, v) when q_ref ≡ 0 and there is no current limit, so
// its matrices are its responses to unit vectors.
ControllerMatrices probe_controller(const LoopParams& p, const ControllerLayout& l) {
  ControllerConfig cfg;
  cfg.sample_time = p.sample_time;
  const bool pd = l.pd;
  cfg.pd = PdGains{pd ? p.kp : 0.0, pd ? p.kd : 0.0, p.derivative_on, p.sample_time};
  cfg.dob = DobParams{p.dob_variant, p.dob_bandwidth, p.alpha, 1.0, p.sample_time};
  cfg.reference.type = ReferenceType::step;
  cfg.reference.amplitude = 0.0;
  cfg.current_limit.reset();
  cfg.digital_gv_ts = p.digital_filter() ? *p.velocity_bandwidth * p.sample_time : 0.0;

  const int n = l.size();
  ControllerMatrices m;
  m.a.resize(n, n);
  m.b.resize(n, 2);
  m.c.resize(n);
  m.v_prev_index = pd ? 1 : 0;
  m.filter_index = l.digital_filter ? n - 1 : -1;
  Eigen::VectorXd next(n);
  for (int j = 0; j < n + 2; ++j) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    double q = 0.0;
    double v = 0.0;
    if (j < n) {
      x(j) = 1.0;
    } else if (j == n) {
      q = 1.0;
    } else {
      v = 1.0;
    }
    ControllerState s = unpack(l, p, x);
    const double current = controller_step(cfg, s, 0, q, v).current;
    pack(l, p, s, next);
    if (j < n) {
      m.a.col(j) = next;
      m.c(j) = current;
    } else {
      m.b.col(j - n) = next;
      m.d(j - n) = current;
    }
  }
  return m;
}

Eigen::RowVectorXd unit_row(Eigen::Index n, Eigen::Index i) {
  Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(n);
  r(i) = 1.0;
  return r;
}

}  // namespace

DiscreteSystem compose_loop(const LoopParams& p, LoopBreak brk) {
  const bool inner = brk == LoopBreak::inner_open || brk == LoopBreak::inner_closed;
  return compose_loop(p, brk, plant_model(p, !inner));
}

DiscreteSystem compose_loop(const LoopParams& p, LoopBreak brk, const PlantModel& plant) {
  ControllerLayout layout;
  layout.pd = plant.with_position;
  layout.current_prev = p.dob_variant == DobVariant::time_aligned;
  layout.digital_filter = p.digital_filter();
  const ControllerMatrices ctl = probe_controller(p, layout);

  const DelayedZoh& zoh = plant.zoh;
  const int d = zoh.delay.whole;
  const bool split = zoh.delay.fraction > 0.0;
  const int np = plant.size;
  const int nc = layout.size();
  const int npos = plant.position_states();
  const int nd = d + (split ? 1 : 0);
  const int n = np + nc + npos + nd;
  const int c0 = np;
  const int p0 = np + nc;
  const int z0 = np + nc + npos;
  const int q_seen = npos > 0 ? p0 + npos - 1 : 0;  // the position the controller sees

  // Measurements y = [q; v] = Y·x + Yw·w.
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(2, n);
  Eigen::Vector2d yw = Eigen::Vector2d::Zero();
  if (brk == LoopBreak::position) {
    yw(0) = 1.0;
  } else if (plant.with_position) {
    y(0, q_seen) = 1.0;
  }
  y(1, plant.measured_velocity) = 1.0;

  // Controller output I = U·x + Uw·w.
  Eigen::RowVectorXd u = ctl.d * y;
  u.segment(c0, nc) += ctl.c;
  const double uw = ctl.d * yw;

  // Command entering the delay line.
  const bool break_at_command = brk == LoopBreak::plant_input || brk == LoopBreak::inner_open;
  Eigen::RowVectorXd cmd = break_at_command ? Eigen::RowVectorXd::Zero(n) : u;
  const double cmd_w = break_at_command ? 1.0 : uw;

  // Command applied for the last (1 − f)·T_s of the interval, and the one for the first f·T_s.
  Eigen::RowVectorXd u_new = d == 0 ? cmd : unit_row(n, z0 + d - 1);
  const double u_new_w = d == 0 ? cmd_w : 0.0;

  DiscreteSystem sys;
  sys.sample_time = p.sample_time;
  sys.velocity_index = plant.velocity_index;
  sys.A = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd bw = Eigen::VectorXd::Zero(n);

  sys.A.topLeftCorner(np, np) = zoh.phi;
  sys.A.topRows(np) += zoh.gamma_new * u_new;
  bw.head(np) += zoh.gamma_new * u_new_w;
  if (split) sys.A.block(0, z0 + d, np, 1) += zoh.gamma_old;

  sys.A.middleRows(c0, nc) = ctl.b * y;
  sys.A.block(c0, c0, nc, nc) += ctl.a;
  bw.segment(c0, nc) = ctl.b * yw;

  if (npos > 0) {
    // Position delay chain: p_0 = q(t_k − f_p·T_s) (or q[k−1] when f_p = 0), then shifts.
    if (plant.position_delay.fraction > 0.0) {
      sys.A.row(p0).head(np) = plant.partial_phi;
      sys.A.row(p0) += plant.partial_new * u_new;
      bw(p0) += plant.partial_new * u_new_w;
      if (split) sys.A(p0, z0 + d) += plant.partial_old;
    } else {
      sys.A(p0, 0) = 1.0;
    }
    for (int i = 1; i < npos; ++i) sys.A(p0 + i, p0 + i - 1) = 1.0;
  }

  if (nd > 0) {
    sys.A.row(z0) = cmd;
    bw(z0) = cmd_w;
    for (int i = 1; i < nd; ++i) sys.A(z0 + i, z0 + i - 1) = 1.0;
  }

  switch (brk) {
    case LoopBreak::none:
    case LoopBreak::inner_closed:
      break;
    case LoopBreak::position:
      sys.B = bw;
      sys.C = unit_row(n, q_seen);
      sys.D = 0.0;
      break;
    case LoopBreak::plant_input:
    case LoopBreak::inner_open:
      sys.B = bw;
      sys.C = u;
      sys.D = uw;
      break;
  }
  return sys;
}

DelayedLoop compose_delayed(const LoopParams& p, LoopBreak brk, const PlantModel& plant) {
  // The rows of compose_loop without the delay chain: the command enters the plant rows only
  // through E(z) = Γ_new·z^−d + Γ_old·z^−d−1 (delayed_loop.hpp).
  ControllerLayout layout;
  layout.pd = plant.with_position;
  layout.current_prev = p.dob_variant == DobVariant::time_aligned;
  layout.digital_filter = p.digital_filter();
  const ControllerMatrices ctl = probe_controller(p, layout);
  const DelayedZoh& zoh = plant.zoh;
  const int np = plant.size;
  const int nc = layout.size();
  const int npos = plant.position_states();  // part of the core (they do not scale with d)
  const int n = np + nc + npos;
  const int c0 = np;
  const int p0 = np + nc;
  const int q_seen = npos > 0 ? p0 + npos - 1 : 0;

  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(2, n);
  Eigen::Vector2d yw = Eigen::Vector2d::Zero();
  if (brk == LoopBreak::position) {
    yw(0) = 1.0;
  } else if (plant.with_position) {
    y(0, q_seen) = 1.0;
  }
  y(1, plant.measured_velocity) = 1.0;
  Eigen::RowVectorXd u = ctl.d * y;
  u.segment(c0, nc) += ctl.c;
  const double uw = ctl.d * yw;
  const bool break_at_command = brk == LoopBreak::plant_input || brk == LoopBreak::inner_open;

  DelayedLoop sys;
  sys.sample_time = p.sample_time;
  sys.whole = zoh.delay.whole;
  sys.split = zoh.delay.fraction > 0.0;
  sys.cmd = break_at_command ? Eigen::RowVectorXd::Zero(n) : u;
  sys.cmd_w = break_at_command ? 1.0 : uw;
  sys.a0 = Eigen::MatrixXd::Zero(n, n);
  sys.a0.topLeftCorner(np, np) = zoh.phi;
  sys.a0.middleRows(c0, nc) = ctl.b * y;
  sys.a0.block(c0, c0, nc, nc) += ctl.a;
  sys.b0 = Eigen::VectorXd::Zero(n);
  sys.b0.segment(c0, nc) = ctl.b * yw;
  sys.gamma_new = Eigen::VectorXd::Zero(n);
  sys.gamma_new.head(np) = zoh.gamma_new;
  sys.gamma_old = Eigen::VectorXd::Zero(n);
  if (sys.split) sys.gamma_old.head(np) = zoh.gamma_old;
  if (npos > 0) {
    if (plant.position_delay.fraction > 0.0) {
      sys.a0.row(p0).head(np) = plant.partial_phi;
      sys.gamma_new(p0) = plant.partial_new;
      if (sys.split) sys.gamma_old(p0) = plant.partial_old;
    } else {
      sys.a0(p0, 0) = 1.0;
    }
    for (int i = 1; i < npos; ++i) sys.a0(p0 + i, p0 + i - 1) = 1.0;
  }
  switch (brk) {
    case LoopBreak::position:
      sys.c = unit_row(n, q_seen);
      sys.d = 0.0;
      break;
    case LoopBreak::plant_input:
    case LoopBreak::inner_open:
      sys.c = u;
      sys.d = uw;
      break;
    default:
      sys.c = Eigen::RowVectorXd::Zero(n);
      sys.d = 0.0;
      sys.b0.setZero();
      sys.cmd_w = 0.0;
      break;
  }
  return sys;
}

Eigen::MatrixXd balance(Eigen::MatrixXd a) {
  // Parlett–Reinsch diagonal similarity D⁻¹·A·D with powers of 2 (as LAPACK gebal): equalises
  // row and column norms so that the eigenvalues are computed to the accuracy of the data
  // (the PD row carries K_D/T_s, the DOb row g·T_s).
  // Bounded: at most 100 sweeps (LAPACK converges in a few), and non-finite norms are skipped
  // (a 1e308 bandwidth must not loop forever).
  const Eigen::Index n = a.rows();
  if (!a.allFinite()) return a;
  bool converged = false;
  for (int sweep = 0; sweep < 100 && !converged; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = a.col(i).lpNorm<1>() - std::abs(a(i, i));
      const double r = a.row(i).lpNorm<1>() - std::abs(a(i, i));
      if (c == 0.0 || r == 0.0 || !std::isfinite(c) || !std::isfinite(r)) continue;
      double f = 1.0;
      const double total = c + r;
      double cc = c;
      double rr = r;
      for (int step = 0; step < 2100 && cc < rr / 2.0; ++step) {
        cc *= 2.0;
        rr /= 2.0;
        f *= 2.0;
      }
      for (int step = 0; step < 2100 && cc >= rr * 2.0; ++step) {
        cc /= 2.0;
        rr *= 2.0;
        f /= 2.0;
      }
      if (cc + rr < 0.95 * total) {
        converged = false;
        a.col(i) *= f;
        a.row(i) /= f;
      }
    }
  }
  return a;
}

std::vector<Pole> significant_poles(const Eigen::MatrixXd& a) {
  std::vector<Pole> poles;
  if (a.rows() == 0) return poles;
  Eigen::EigenSolver<Eigen::MatrixXd> es(balance(a), false);
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    Pole z = es.eigenvalues()(i);
    if (std::abs(z) <= 1e-9) continue;
    if (std::abs(z.imag()) < 1e-14 * std::max(1.0, std::abs(z))) z = Pole(z.real(), 0.0);
    poles.push_back(z);
  }
  std::sort(poles.begin(), poles.end(), [](const Pole& l, const Pole& r) {
    if (std::abs(l) != std::abs(r)) return std::abs(l) > std::abs(r);
    if (l.real() != r.real()) return l.real() > r.real();
    return l.imag() > r.imag();
  });
  return poles;
}

double max_modulus(const std::vector<Pole>& poles) {
  double m = 0.0;
  for (const Pole& z : poles) m = std::max(m, std::abs(z));
  return m;
}

bool is_stable(const std::vector<Pole>& poles) { return max_modulus(poles) < 1.0 - kStabilityTolerance; }

std::vector<Pole> outer_poles(const LoopParams& p) { return outer_poles(p, plant_model(p, true)); }

bool structured(const PlantModel& plant) {
  // A position delay longer than the core allows keeps the loop dense (check_analysis_range
  // bounds that case).
  return plant.zoh.delay.whole + (plant.zoh.delay.fraction > 0.0 ? 1 : 0) > kDenseDelayStates &&
         plant.size + 5 + plant.position_states() <= kMaxStructuralCore;
}

int dense_states(const PlantModel& plant) {
  return plant.size + 5 + plant.position_states() + plant.zoh.delay.whole + (plant.zoh.delay.fraction > 0.0 ? 1 : 0);
}

std::vector<Pole> outer_poles(const LoopParams& p, const PlantModel& plant) {
  if (structured(plant)) return delayed_poles(compose_delayed(p, LoopBreak::none, plant));
  return significant_poles(compose_loop(p, LoopBreak::none, plant).A);
}

bool outer_stable(const LoopParams& p, const PlantModel& plant) {
  if (structured(plant)) return is_stable(compose_delayed(p, LoopBreak::none, plant));
  return is_stable(outer_poles(p, plant));
}

std::vector<Pole> inner_poles(const LoopParams& p) { return inner_poles(p, plant_model(p, false)); }

std::vector<Pole> inner_poles(const LoopParams& p, const PlantModel& velocity_plant) {
  if (structured(velocity_plant)) {
    // The drift root z = 1 divided out of P (synthetic division, remainder ≈ 0 dropped).
    const std::vector<double> c = characteristic_polynomial(compose_delayed(p, LoopBreak::inner_closed, velocity_plant));
    std::vector<double> q(c.size() - 1);
    double carry = 0.0;
    for (std::size_t j = c.size() - 1; j >= 1; --j) {
      carry = c[j] + carry;
      q[j - 1] = carry;
    }
    std::vector<Pole> poles;
    for (Pole z : polynomial_roots(q)) {
      if (std::abs(z) <= 1e-9) continue;
      if (std::abs(z.imag()) < 1e-12 * std::max(1.0, std::abs(z))) z = Pole(z.real(), 0.0);
      poles.push_back(z);
    }
    std::sort(poles.begin(), poles.end(), [](const Pole& l, const Pole& r) {
      if (std::abs(l) != std::abs(r)) return std::abs(l) > std::abs(r);
      if (l.real() != r.real()) return l.real() > r.real();
      return l.imag() > r.imag();
    });
    return poles;
  }
  const DiscreteSystem sys = compose_loop(p, LoopBreak::inner_closed, velocity_plant);
  const Eigen::Index n = sys.A.rows();
  // Drift eigenvector r (eigenvalue 1): every velocity-like state = 1 (q̇, analog v_f, v[k−1],
  // digital v_f), τ̂ = I[k−1] = delay line = 0. Deflate it with T = I + (r − e_j)·e_jᵀ.
  Eigen::VectorXd r = Eigen::VectorXd::Zero(n);
  r(velocity_plant.velocity_index) = 1.0;
  if (velocity_plant.measured_velocity != velocity_plant.velocity_index) r(velocity_plant.measured_velocity) = 1.0;
  const int c0 = velocity_plant.size;
  r(c0) = 1.0;  // v[k−1] (no PD state in the inner model)
  const bool time_aligned = p.dob_variant == DobVariant::time_aligned;
  if (p.digital_filter()) r(c0 + 2 + (time_aligned ? 1 : 0)) = 1.0;
  const int j = velocity_plant.velocity_index;
  Eigen::MatrixXd t = Eigen::MatrixXd::Identity(n, n);
  t.col(j) = r;
  const Eigen::MatrixXd a = t.inverse() * sys.A * t;
  Eigen::MatrixXd reduced(n - 1, n - 1);
  for (Eigen::Index row = 0, rr = 0; row < n; ++row) {
    if (row == j) continue;
    for (Eigen::Index col = 0, cc = 0; col < n; ++col) {
      if (col == j) continue;
      reduced(rr, cc++) = a(row, col);
    }
    ++rr;
  }
  return significant_poles(reduced);
}

}  // namespace doblab::analysis
