// Servo plant integration against exact solutions (docs/design.md §2).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/model/disturbance.hpp"
#include "core/model/servo_plant.hpp"

using namespace doblab;

namespace {
PlantParams pure_inertia() {
  PlantParams p;
  p.inertia = 0.003;
  p.torque_constant = 0.25;
  p.disturbance.friction = Friction{0.0, 0.01, 0.0};
  return p;
}
constexpr double kTs = 1e-4;
}  // namespace

// Constant current, load step inside a sample interval (a breakpoint): piecewise parabola.
TEST(ServoPlant, ConstantCurrentIsExactWithLoadStepBreakpoint) {
  PlantParams p = pure_inertia();
  p.initial_position = 0.3;
  p.initial_velocity = -1.5;
  const double ts_step = 0.25 * kTs + 37 * kTs;  // inside interval 37
  p.disturbance.load_steps = {{ts_step, 0.1}};
  const ServoPlant plant(p, kTs);
  EXPECT_TRUE(plant.is_linear());
  const double I = 2.0;
  const double a1 = p.torque_constant * I / p.inertia, a2 = (p.torque_constant * I - 0.1) / p.inertia;
  auto exact = [&](double t) {
    const double tq = std::min(t, ts_step);
    double q = 0.3 - 1.5 * tq + 0.5 * a1 * tq * tq;
    double v = -1.5 + a1 * tq;
    if (t > ts_step) {
      const double h = t - ts_step;
      q += v * h + 0.5 * a2 * h * h;
      v += a2 * h;
    }
    return std::pair{q, v};
  };
  PlantState s = plant.initial_state();
  for (int k = 1; k <= 10000; ++k) {
    s = plant.advance(s, (k - 1) * kTs, kTs, I);
    const auto [q, v] = exact(k * kTs);
    ASSERT_NEAR(s.q, q, 1e-12 * std::max(1.0, std::abs(q))) << k;
    ASSERT_NEAR(s.qdot, v, 1e-12 * std::max(1.0, std::abs(v))) << k;
  }
  // Without the breakpoint split the step would be smeared over interval 37: check that interval.
  PlantState x{0.0, 0.0, 0.0};
  x = plant.advance(x, 37 * kTs, kTs, I);
  const double h1 = 0.25 * kTs, h2 = 0.75 * kTs;
  const double q_exp = 0.5 * a1 * h1 * h1 + a1 * h1 * h2 + 0.5 * a2 * h2 * h2;
  EXPECT_NEAR(x.q, q_exp, 1e-20);
}

// Viscous friction only: J q̈ = K I − b q̇, exact exponential solution.
TEST(ServoPlant, ViscousFrictionIsExact) {
  PlantParams p = pure_inertia();
  p.disturbance.friction.viscous = 0.03;
  p.initial_velocity = 2.0;
  const ServoPlant plant(p, kTs);
  EXPECT_TRUE(plant.is_linear());
  const double I = 1.0, beta = 0.03 / p.inertia, vinf = p.torque_constant * I / 0.03;
  PlantState s = plant.initial_state();
  for (int k = 1; k <= 10000; ++k) {
    s = plant.advance(s, (k - 1) * kTs, kTs, I);
    const double t = k * kTs;
    const double v = vinf + (2.0 - vinf) * std::exp(-beta * t);
    const double q = vinf * t + (2.0 - vinf) / beta * (1.0 - std::exp(-beta * t));
    ASSERT_NEAR(s.qdot, v, 1e-12 * std::max(1.0, std::abs(v))) << k;
    ASSERT_NEAR(s.q, q, 1e-12 * std::max(1.0, std::abs(q))) << k;
  }
}

// Analog velocity filter v̇_f = g_v(q̇ − v_f) with a constant acceleration a:
//   v_f(t) = v(t) − a/g_v + (v_f0 − v0 + a/g_v)·e^(−g_v t).
TEST(ServoPlant, AnalogVelocityFilterIsExact) {
  PlantParams p = pure_inertia();
  p.sensor.velocity_bandwidth = 300.0;
  p.sensor.velocity_filter = VelocityFilter::analog;
  p.initial_velocity = 0.5;  // v_f(0) = v(0)
  const ServoPlant plant(p, kTs);
  ASSERT_TRUE(plant.has_analog_filter());
  const double I = 0.6, a = p.torque_constant * I / p.inertia, gv = 300.0;
  PlantState s = plant.initial_state();
  for (int k = 1; k <= 2000; ++k) {
    s = plant.advance(s, (k - 1) * kTs, kTs, I);
    const double t = k * kTs;
    const double vf = 0.5 + a * t - a / gv + (a / gv) * std::exp(-gv * t);
    ASSERT_NEAR(s.v_filter, vf, 1e-12 * std::max(1.0, std::abs(vf))) << k;
  }
}

namespace {
// Open loop with Coulomb + viscous friction and a ZoH sine current (q̇ crosses zero 10×/s).
double friction_run(int substeps, std::vector<double>* q_out = nullptr) {
  PlantParams p = pure_inertia();
  p.disturbance.friction = Friction{0.05, 0.01, 0.002};
  p.disturbance.load_steps = {{0.5, 0.02}};
  p.substeps = substeps;
  const ServoPlant plant(p, kTs);
  EXPECT_FALSE(plant.is_linear());
  PlantState s = plant.initial_state();
  double last = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const double I = 0.4 * std::sin(2.0 * std::numbers::pi * 5.0 * k * kTs);
    s = plant.advance(s, k * kTs, kTs, I);
    if (q_out) q_out->push_back(s.q);
    last = s.q;
  }
  return last;
}
}  // namespace

TEST(ServoPlant, FrictionConvergesWithSubstepsAndMeetsOneNanoradian) {
  std::vector<double> ref;
  friction_run(256, &ref);
  std::vector<double> errs;
  for (int n : {2, 4, 8, 16}) {  // (1 equals 2: h_stiff already asks for 2)
    std::vector<double> q;
    friction_run(n, &q);
    double worst = 0.0;
    for (std::size_t k = 0; k < q.size(); ++k) worst = std::max(worst, std::abs(q[k] - ref[k]));
    errs.push_back(worst);
  }
  for (std::size_t i = 0; i + 1 < errs.size(); ++i) {
    EXPECT_LT(errs[i + 1], errs[i]) << i;
  }
  EXPECT_GT(errs[0] / errs[2], 30.0);  // 4th order: ×4 sub-steps gain ≈ ×256, far more than ×16
  EXPECT_LE(errs[2], 1e-9) << "default substeps = 8";
  RecordProperty("err_substeps_8", std::to_string(errs[2]));
  // The motion is real (the comparison is not between zeros).
  EXPECT_GT(*std::max_element(ref.begin(), ref.end()) - *std::min_element(ref.begin(), ref.end()), 0.01);
}

TEST(ServoPlant, SaturationAndDisturbance) {
  PlantParams p = pure_inertia();
  p.current_limit = 1.5;
  p.disturbance.friction = Friction{0.05, 0.01, 0.002};
  p.disturbance.load_steps = {{0.2, 0.1}, {0.4, -0.3}};
  p.disturbance.sine = SineLoad{0.01, 2.0};
  const ServoPlant plant(p, kTs);
  EXPECT_EQ(plant.saturate(3.0), 1.5);
  EXPECT_EQ(plant.saturate(-3.0), -1.5);
  EXPECT_EQ(plant.saturate(0.7), 0.7);
  const PlantState s{0.0, 0.004, 0.0};
  const double t = 0.45;
  const double expect = 0.1 - 0.3 + 0.01 * std::sin(2 * std::numbers::pi * 2.0 * t) + 0.05 * std::tanh(0.4) +
                        0.002 * 0.004;
  EXPECT_NEAR(plant.disturbance_at(t, s), expect, 1e-15);
  // A saturated command accelerates like the limit: frictionless check.
  PlantParams q = pure_inertia();
  q.current_limit = 1.0;
  const ServoPlant sat(q, kTs);
  const PlantState x = sat.advance(PlantState{}, 0.0, kTs, 50.0);
  EXPECT_NEAR(x.qdot, 0.25 / 0.003 * kTs, 1e-15);
}
