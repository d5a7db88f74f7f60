// The two-link arm of core/model/planar_2r.hpp pinned against its Lagrangian written from the
// kinematics (centre-of-mass positions and velocities, not the closed-form a1..a3): M as the
// Hessian of the kinetic energy in q̇, C·q̇ = Ṁ·q̇ − ∂T/∂q and G = ∂V/∂q by finite differences at
// random states; energy conserved by RK4 without torque.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/model/planar_2r.hpp"

using namespace doblab;
using Eigen::Vector2d;

namespace {

Planar2rParams arm(double payload = 0.4, double gravity = 9.81) {
  Planar2rParams p;
  p.gravity = gravity;
  p.links = {ArmLink{0.30, 2.0, 0.15, 0.015}, ArmLink{0.25, 1.0, 0.11, 0.005}};
  p.payload = payload;
  p.rotor = {0.003, 0.002};
  return p;
}

// T(q, q̇) from the kinematics: each link's centre of mass and rotation, the payload at the tip,
// each rotor spinning at its own joint rate.
double kinetic(const Planar2rParams& p, const Vector2d& q, const Vector2d& v) {
  const ArmLink &a = p.links[0], &b = p.links[1];
  const double w1 = v(0), w12 = v(0) + v(1);
  const Vector2d c1v = a.com * w1 * Vector2d(-std::sin(q(0)), std::cos(q(0)));
  const Vector2d e1v = a.length * w1 * Vector2d(-std::sin(q(0)), std::cos(q(0)));
  const Vector2d dir12(-std::sin(q(0) + q(1)), std::cos(q(0) + q(1)));
  const Vector2d c2v = e1v + b.com * w12 * dir12;
  const Vector2d tipv = e1v + b.length * w12 * dir12;
  return 0.5 * a.mass * c1v.squaredNorm() + 0.5 * a.inertia * w1 * w1 + 0.5 * b.mass * c2v.squaredNorm() +
         0.5 * b.inertia * w12 * w12 + 0.5 * p.payload * tipv.squaredNorm() + 0.5 * p.rotor[0] * v(0) * v(0) +
         0.5 * p.rotor[1] * v(1) * v(1);
}

double potential(const Planar2rParams& p, const Vector2d& q) {
  const ArmLink &a = p.links[0], &b = p.links[1];
  const double y1 = a.com * std::sin(q(0));
  const double e1 = a.length * std::sin(q(0));
  const double y2 = e1 + b.com * std::sin(q(0) + q(1));
  const double tip = e1 + b.length * std::sin(q(0) + q(1));
  return p.gravity * (a.mass * y1 + b.mass * y2 + p.payload * tip);
}

Vector2d unit(int i) { return i == 0 ? Vector2d(1, 0) : Vector2d(0, 1); }

}  // namespace

TEST(Planar2r, MassCoriolisAndGravityEqualTheLagrangianAtRandomStates) {
  const Planar2rParams p = arm();
  const Planar2r model(p);
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-4.0, 4.0);
  const double h = 1e-4;
  for (int trial = 0; trial < 25; ++trial) {
    const Vector2d q(angle(rng), angle(rng)), v(rate(rng), rate(rng));
    const Eigen::Matrix2d m = model.mass(q);
    // M_ij = ∂²T/∂q̇i∂q̇j (T is quadratic in q̇: the central difference is exact up to rounding)
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        const double d = (kinetic(p, q, v + h * unit(i) + h * unit(j)) - kinetic(p, q, v + h * unit(i) - h * unit(j)) -
                          kinetic(p, q, v - h * unit(i) + h * unit(j)) + kinetic(p, q, v - h * unit(i) - h * unit(j))) /
                         (4 * h * h);
        EXPECT_NEAR(m(i, j), d, 1e-7) << "M(" << i << "," << j << ") at trial " << trial;
      }
    }
    // (C·q̇)_i = Σ_j ∂M_ij/∂q_k·q̇_k·q̇_j − ∂T/∂q_i
    Vector2d cq = Vector2d::Zero();
    for (int i = 0; i < 2; ++i) {
      double mdot_v = 0.0;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Matrix2d dm = (model.mass(q + h * unit(k)) - model.mass(q - h * unit(k))) / (2 * h);
        mdot_v += v(k) * dm.row(i).dot(v);
      }
      const double dt_dq = (kinetic(p, q + h * unit(i), v) - kinetic(p, q - h * unit(i), v)) / (2 * h);
      cq(i) = mdot_v - dt_dq;
    }
    const Vector2d c = model.coriolis(q, v);
    EXPECT_NEAR(c(0), cq(0), 1e-6 * (1 + std::abs(cq(0))));
    EXPECT_NEAR(c(1), cq(1), 1e-6 * (1 + std::abs(cq(1))));
    const Vector2d g = model.gravity(q);
    for (int i = 0; i < 2; ++i) {
      const double dv = (potential(p, q + h * unit(i)) - potential(p, q - h * unit(i))) / (2 * h);
      EXPECT_NEAR(g(i), dv, 1e-6);
    }
  }
}

TEST(Planar2r, TheInertiaRangeOfJointOneIsTheArmsWorkspace) {
  const Planar2r model(arm());
  const auto [lo, hi] = model.diagonal_range(0);
  EXPECT_NEAR(lo, model.mass(Vector2d(0.3, M_PI))(0, 0), 1e-15);  // stretched back on itself
  EXPECT_NEAR(hi, model.mass(Vector2d(-1.0, 0.0))(0, 0), 1e-15);  // stretched out
  const auto [lo2, hi2] = model.diagonal_range(1);
  EXPECT_EQ(lo2, hi2);
  EXPECT_DOUBLE_EQ(lo2, model.mass(Vector2d(0.0, 1.0))(1, 1));
}

TEST(Planar2r, EnergyIsConservedWithoutTorque) {
  for (const double g : {0.0, 9.81}) {
    const Planar2r model(arm(0.4, g));
    ArmState s;
    s.q = Vector2d(0.4, -0.9);
    s.qdot = Vector2d(2.0, -3.0);
    const double e0 = model.energy(s);
    const auto no_torque = [](double, const Vector2d&) { return Vector2d::Zero().eval(); };
    // 2 s at 1e-3 per sample, 64 sub-steps each
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
      s = model.rk4(s, k * 1e-3, 1e-3, 64, no_torque);
      worst = std::max(worst, std::abs(model.energy(s) - e0));
    }
    EXPECT_LT(worst, 1e-9 * std::abs(e0) + 1e-12) << "g = " << g << ", E0 = " << e0;
    EXPECT_GT(std::abs(s.q(1) + 0.9), 0.5);  // it moved
  }
}

TEST(Planar2r, APayloadChangeKeepsTheStateAndChangesTheTerms) {
  Planar2r model(arm(0.0));
  const double a2 = model.a2();
  model.set_payload(0.5);
  EXPECT_NEAR(model.a2() - a2, 0.5 * 0.30 * 0.25, 1e-15);
  EXPECT_NEAR(model.a3(), 0.005 + 1.0 * 0.11 * 0.11 + 0.5 * 0.25 * 0.25, 1e-15);
}
