#include "core/model/servo_plant.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>

#include "core/model/disturbance.hpp"

namespace doblab {

namespace {
constexpr std::size_t kCacheSize = 8;
constexpr double kMaxStepsPerSample = 256.0;
}

ServoPlant::ServoPlant(const PlantParams& params, double sample_time) : p_(params), ts_(sample_time) {
  if (p_.sensor.velocity_bandwidth && p_.sensor.velocity_filter == VelocityFilter::analog) {
    analog_gv_ = *p_.sensor.velocity_bandwidth;
  }
  linear_ = p_.disturbance.friction.coulomb == 0.0 && p_.disturbance.sine.amplitude == 0.0;
  for (const auto& s : p_.disturbance.load_steps) breakpoints_.push_back(s.time);
  std::sort(breakpoints_.begin(), breakpoints_.end());
  cache_.reserve(kCacheSize);
}

PlantState ServoPlant::initial_state() const {
  PlantState s;
  s.q = p_.initial_position;
  s.qdot = p_.initial_velocity;
  s.v_filter = p_.initial_velocity;
  return s;
}

double ServoPlant::saturate(double current) const {
  if (!p_.current_limit) return current;
  return std::clamp(current, -*p_.current_limit, *p_.current_limit);
}

double ServoPlant::disturbance_at(double t, const PlantState& s) const {
  return disturbance_torque(p_.disturbance, t, s.qdot);
}

PlantState ServoPlant::advance(const PlantState& s, double t0, double h, double current) const {
  const double i = saturate(current);
  const double t1 = t0 + h;
  // A breakpoint closer than this to a piece boundary belongs to the boundary.
  const double snap = 1e-9 * ts_;
  PlantState x = s;
  double t = t0;
  for (double b : breakpoints_) {
    if (b > t + snap && b < t1 - snap) {
      x = advance_piece(x, t, b - t, i);
      t = b;
    }
  }
  return advance_piece(x, t, t1 - t, i);
}

PlantState ServoPlant::advance_piece(const PlantState& s, double t0, double h, double current) const {
  if (h <= 0.0) return s;
  return linear_ ? exact_piece(s, t0, h, current) : rk4_piece(s, t0, h, current);
}

const ServoPlant::Discretisation& ServoPlant::discretisation(double h) const {
  for (const auto& d : cache_) {
    if (d.h == h) return d;
  }
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 1) = 1.0;
  m(1, 1) = -p_.disturbance.friction.viscous / p_.inertia;
  m(1, 3) = 1.0;
  m(2, 1) = analog_gv_;
  m(2, 2) = -analog_gv_;
  const Eigen::Matrix4d e = (m * h).exp();
  Discretisation d;
  d.h = h;
  d.phi = e.topLeftCorner<3, 3>();
  d.gamma = e.topRightCorner<3, 1>();
  if (cache_.size() < kCacheSize) {
    cache_.push_back(d);
    return cache_.back();
  }
  cache_[cache_next_] = d;
  const std::size_t at = cache_next_;
  cache_next_ = (cache_next_ + 1) % kCacheSize;
  return cache_[at];
}

PlantState ServoPlant::exact_piece(const PlantState& s, double t0, double h, double current) const {
  // Load steps are constant on the piece (it was split at each step time), the multisine too.
  const double mid = t0 + 0.5 * h;
  const double load = step_load(p_.disturbance, mid) + multisine_load(p_.disturbance.multisine, mid);
  const double u = (p_.torque_constant * current - load) / p_.inertia;
  const auto& d = discretisation(h);
  const Eigen::Vector3d x(s.q, s.qdot, s.v_filter);
  const Eigen::Vector3d y = d.phi * x + d.gamma * u;
  return PlantState{y(0), y(1), analog_gv_ > 0.0 ? y(2) : s.v_filter};
}

PlantState ServoPlant::rk4_piece(const PlantState& s, double t0, double h, double current) const {
  const auto& f = p_.disturbance.friction;
  // Work per sample is bounded: at most kMaxStepsPerSample RK4 steps per T_s of piece length.
  // The config bounds F_c·T_s/(J_m·v_s) ≤ 10 and substeps ≤ 32, so the base count below is at
  // most 100 per sample; the clamp (in double, before any conversion) keeps a value that was
  // never validated from overflowing the int (UBSan: float-cast-overflow for v_s → 0).
  const double step_cap = std::ceil(kMaxStepsPerSample * h / ts_ - 1e-9);
  double n_wanted = std::ceil(p_.substeps * h / ts_ - 1e-9);
  if (f.coulomb > 0.0) {
    const double h_stiff = 0.1 * f.coulomb_velocity * p_.inertia / f.coulomb;
    n_wanted = std::max(n_wanted, std::ceil(h / h_stiff - 1e-9));
  }
  if (!(n_wanted >= 1.0)) n_wanted = 1.0;  // also NaN
  const int n = static_cast<int>(std::min(n_wanted, std::max(1.0, step_cap)));
  // Steps the velocity-band control below may shorten before it falls back to h_base (which is
  // stable: h_base ≤ h_stiff): a crossing of the band costs ≈ 5·substeps steps.
  double band_budget = std::max(0.0, step_cap - n);
  const double h_base = h / n;
  const double load = step_load(p_.disturbance, t0 + 0.5 * h) + multisine_load(p_.disturbance.multisine, t0 + 0.5 * h);
  const double drive = p_.torque_constant * current - load;
  const double inv_j = 1.0 / p_.inertia;
  const double gv = analog_gv_;
  const bool has_sine = p_.disturbance.sine.amplitude != 0.0;
  auto accel = [&](double t, double qdot) {
    const double sine = has_sine ? sine_load(p_.disturbance, t) : 0.0;
    return (drive - sine - friction_torque(f, qdot)) * inv_j;
  };
  // Velocity-space step control near q̇ = 0, where tanh(q̇/v_s) turns within a time of order
  // v_s/|q̈| that can be much shorter than h_base: there |q̈|·dt ≤ c·v_s (c = 4/substeps, so every
  // step length scales with 1/substeps and RK4 keeps its 4th order). Outside |q̇| < 10·v_s the
  // friction is flat (tanh(10) = 1 − 4e-9) and the base step applies; a step heading into the
  // band stops just inside it.
  const bool coulomb = f.coulomb > 0.0;
  const double c_near = 4.0 / p_.substeps;
  const double v_near = 10.0 * f.coulomb_velocity;
  const double dt_min = 1e-9 * h_base;
  double q = s.q, v = s.qdot, w = s.v_filter;
  double t = 0.0;
  while (t < h) {
    const double tk = t0 + t;
    const double k1v = accel(tk, v);
    double dt = h_base;
    if (coulomb && k1v != 0.0 && band_budget > 0.0) {
      const double abs_a = std::abs(k1v);
      const double dn = c_near * f.coulomb_velocity / abs_a;
      if (std::abs(v) <= v_near) {
        dt = std::min(dt, dn);
      } else if (v * k1v < 0.0) {
        dt = std::min(dt, (std::abs(v) - v_near) / abs_a + dn);
      }
      dt = std::max(dt, dt_min);
      if (dt < h_base) band_budget -= 1.0;
    }
    if (t + dt >= h - 1e-6 * dt) dt = h - t;  // land exactly on the end of the piece
    const double k1q = v, k1w = gv * (v - w);
    const double v2 = v + 0.5 * dt * k1v, w2 = w + 0.5 * dt * k1w;
    const double k2q = v2, k2v = accel(tk + 0.5 * dt, v2), k2w = gv * (v2 - w2);
    const double v3 = v + 0.5 * dt * k2v, w3 = w + 0.5 * dt * k2w;
    const double k3q = v3, k3v = accel(tk + 0.5 * dt, v3), k3w = gv * (v3 - w3);
    const double v4 = v + dt * k3v, w4 = w + dt * k3w;
    const double k4q = v4, k4v = accel(tk + dt, v4), k4w = gv * (v4 - w4);
    q += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    w += dt / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
    if (dt == h - t) break;
    t += dt;
  }
  return PlantState{q, v, gv > 0.0 ? w : s.v_filter};
}

}  // namespace doblab
