// Planar two-link arm with direct-drive joints (docs/design.md §12). q1 from the x axis, q2
// relative to link 1; link i: length l_i, mass m_i, centre of mass lc_i from its joint, inertia
// I_i about its centre of mass; a point payload m_p at the tip of link 2; gravity g along −y;
// J_m,i the rotor inertia of joint i's motor, on the diagonal of M only.
//   a1 = I1 + m1·lc1² + I2 + m2·(l1² + lc2²) + m_p·(l1² + l2²)
//   a2 = m2·l1·lc2 + m_p·l1·l2
//   a3 = I2 + m2·lc2² + m_p·l2²
//   M(q)     = [[a1 + 2·a2·cos q2 + J_m,1, a3 + a2·cos q2], [a3 + a2·cos q2, a3 + J_m,2]]
//   C(q,q̇)·q̇ = [−a2·sin q2·(2·q̇1·q̇2 + q̇2²), a2·sin q2·q̇1²]
//   G(q)     = [b1·g·cos q1 + b2·g·cos(q1+q2), b2·g·cos(q1+q2)],
//              b1 = m1·lc1 + m2·l1 + m_p·l1, b2 = m2·lc2 + m_p·l2
//   M(q)·q̈ + C(q,q̇)·q̇ + G(q) = τ
// Energy E = ½·q̇ᵀ·M(q)·q̇ + b1·g·sin q1 + b2·g·sin(q1+q2) (constant without τ).
// Integration: classical RK4 with a fixed number of equal steps per piece; τ(t, q̇) is the
// caller's (each joint's drive, load and friction), evaluated at every stage.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <utility>

namespace doblab {

struct ArmLink {
  double length = 0.0;   // l, m
  double mass = 0.0;     // m, kg
  double com = 0.0;      // lc, m from the joint, ≤ l
  double inertia = 0.0;  // I about the centre of mass, kg·m²
};

struct Planar2rParams {
  double gravity = 9.81;  // m/s² along −y
  std::array<ArmLink, 2> links{};
  double payload = 0.0;                 // m_p, kg at the tip of link 2
  std::array<double, 2> rotor{};        // J_m,1, J_m,2 (the axes' plant.inertia)
};

struct ArmState {
  Eigen::Vector2d q = Eigen::Vector2d::Zero();
  Eigen::Vector2d qdot = Eigen::Vector2d::Zero();
};

class Planar2r {
 public:
  explicit Planar2r(const Planar2rParams& p);

  // The payload from now on (q, q̇ unchanged: no momentum jump).
  void set_payload(double mass);
  const Planar2rParams& params() const { return p_; }
  double a1() const { return a1_; }
  double a2() const { return a2_; }
  double a3() const { return a3_; }

  Eigen::Matrix2d mass(const Eigen::Vector2d& q) const;
  Eigen::Vector2d coriolis(const Eigen::Vector2d& q, const Eigen::Vector2d& qdot) const;  // C(q,q̇)·q̇
  Eigen::Vector2d gravity(const Eigen::Vector2d& q) const;
  // q̈ = M⁻¹·(τ − C·q̇ − G)
  Eigen::Vector2d acceleration(const Eigen::Vector2d& q, const Eigen::Vector2d& qdot, const Eigen::Vector2d& tau) const;
  double energy(const ArmState& s) const;
  // M_ii over every q (M_11 varies with cos q2 in [−1, 1]; M_22 is constant): {min, max}.
  std::pair<double, double> diagonal_range(int joint) const;

  // `steps` RK4 steps of h/steps over [t0, t0 + h); tau(t, q̇) → joint torques.
  template <class Torque>
  ArmState rk4(const ArmState& s, double t0, double h, int steps, const Torque& tau) const {
    ArmState x = s;
    const double dt = h / steps;
    auto f = [&](double t, const Eigen::Vector2d& q, const Eigen::Vector2d& v) { return acceleration(q, v, tau(t, v)); };
    for (int i = 0; i < steps; ++i) {
      const double t = t0 + i * dt;
      const Eigen::Vector2d k1q = x.qdot, k1v = f(t, x.q, x.qdot);
      const Eigen::Vector2d k2q = x.qdot + 0.5 * dt * k1v, k2v = f(t + 0.5 * dt, x.q + 0.5 * dt * k1q, k2q);
      const Eigen::Vector2d k3q = x.qdot + 0.5 * dt * k2v, k3v = f(t + 0.5 * dt, x.q + 0.5 * dt * k2q, k3q);
      const Eigen::Vector2d k4q = x.qdot + dt * k3v, k4v = f(t + dt, x.q + dt * k3q, k4q);
      x.q += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
      x.qdot += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    return x;
  }

 private:
  void update_terms();
  Planar2rParams p_;
  double a1_ = 0.0, a2_ = 0.0, a3_ = 0.0, b1_ = 0.0, b2_ = 0.0;
};

}  // namespace doblab
