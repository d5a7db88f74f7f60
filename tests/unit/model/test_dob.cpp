// Inner loop of the DOb (docs/design.md §2, paper Eq. 7) pinned with a frictionless pure-inertia plant.
// The signals compared are exact: with ZoH the plant's average acceleration over [t_k, t_k+1)
//   a[k] = (q̇[k+1] − q̇[k])/T_s = (K_τ·I[k] − τ_d[k])/J_m
// so the transfer functions of Eq. 7 hold sample by sample for a[k].
#include <gtest/gtest.h>

#include <cmath>

#include "core/model/dob.hpp"
#include "core/runtime/simulator.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

namespace {

constexpr double kStepTime = 0.01;  // load step at sample 100 (T_s = 1e-4)
constexpr double kTorque = 0.2;

// Fig. 6 plant, no friction, PD off (q̈_des ≡ 0) so that only the disturbance drives the loop.
Scenario disturbance_only(double g, double alpha, double ktn, const char* variant = "paper") {
  return test::paper_scenario(
      "fig6_regulation.yaml",
      {"plant.disturbance.friction.coulomb=0", "plant.disturbance.friction.viscous=0",
       "plant.disturbance.load_steps=[{time: 0.01, torque: 0.2}]", "controller.pd.kp=0", "controller.pd.kd=0",
       "duration=0.03", "controller.dob.bandwidth=" + std::to_string(g), "controller.alpha=" + std::to_string(alpha),
       "controller.nominal_torque_constant=" + std::to_string(ktn), std::string("controller.dob.variant=") + variant});
}

std::vector<double> average_acceleration(const SimulationResult& r, double ts) {
  std::vector<double> a;
  for (std::size_t k = 0; k + 1 < r.samples.size(); ++k) {
    a.push_back((r.samples[k + 1].plant.qdot - r.samples[k].plant.qdot) / ts);
  }
  return a;
}

struct InnerCase {
  double g, alpha, ktn;
};

}  // namespace

// S_i(z) = (z−1)/(z−(1−x)): the acceleration response to a load step τ is
//   a[k] = −(τ/J_m)·(1−x)^(k−k0), k ≥ k0  (a[k] − (1−x)a[k−1] = −(τ_d[k] − τ_d[k−1])/J_m).
// T_i(z) = x/(z−(1−x)) = 1 − S_i: the scaled estimate u[k] = (K_τ/K_τn)·τ̂[k] obeys
//   u[k] = (1−x)·u[k−1] + x·τ_d[k−1].
TEST(DobInnerLoop, PaperSensitivityAndComplementaryMatchEq7) {
  for (const InnerCase c : {InnerCase{1000, 1.0, 0.25}, InnerCase{5000, 1.0, 0.25}, InnerCase{15000, 1.0, 0.25},
                            InnerCase{1000, 0.5, 0.3}, InnerCase{19000, 1.0, 0.2}, InnerCase{3000, 3.0, 0.25}}) {
    const Scenario s = disturbance_only(c.g, c.alpha, c.ktn);
    const double ts = s.sample_time, jm = s.plant.inertia;
    const double x = c.alpha * c.g * ts;
    ASSERT_NEAR(s.x(), x, 1e-12);
    const SimulationResult r = simulate(s);
    ASSERT_FALSE(r.diverged);
    const auto a = average_acceleration(r, ts);
    const auto k0 = static_cast<std::size_t>(std::llround(kStepTime / ts));
    double a_exp = 0.0, td_prev = 0.0, u = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double td = k >= k0 ? kTorque : 0.0;
      a_exp = (1.0 - x) * a_exp - (td - td_prev) / jm;
      ASSERT_NEAR(a[k], a_exp, 1e-9) << "x=" << x << " k=" << k;
      // The closed form too: an independent check of the recursion itself.
      const double closed = k >= k0 ? -(kTorque / jm) * std::pow(1.0 - x, static_cast<double>(k - k0)) : 0.0;
      ASSERT_NEAR(a[k], closed, 1e-9) << "x=" << x << " k=" << k;
      const double tau_hat_scaled = s.plant.torque_constant / s.controller.nominal_torque_constant *
                                    r.samples[k].controller.tau_hat;
      ASSERT_NEAR(tau_hat_scaled, u, 1e-12) << "x=" << x << " k=" << k;
      u = (1.0 - x) * u + x * td;
      td_prev = td;
    }
  }
}

// Reference path of Eq. 7 with the PD closed around it and a load step:
//   a[k] = (1−x)·a[k−1] + α(1+gT_s)·q̈_des[k] − α·q̈_des[k−1] − (τ_d[k] − τ_d[k−1])/J_m
TEST(DobInnerLoop, PaperReferencePathMatchesEq7) {
  for (const InnerCase c : {InnerCase{1000, 1.0, 0.25}, InnerCase{15000, 1.0, 0.25}, InnerCase{2000, 0.4, 0.3},
                            InnerCase{1000, 2.5, 0.25}}) {
    const Scenario s = test::paper_scenario(
        "fig6_regulation.yaml",
        {"plant.disturbance.friction.coulomb=0", "plant.disturbance.friction.viscous=0",
         "plant.disturbance.load_steps=[{time: 0.05, torque: 0.2}]", "duration=0.1",
         "controller.dob.bandwidth=" + std::to_string(c.g), "controller.alpha=" + std::to_string(c.alpha),
         "controller.nominal_torque_constant=" + std::to_string(c.ktn)});
    const double ts = s.sample_time, jm = s.plant.inertia, g = c.g, al = c.alpha;
    const double x = al * g * ts;
    const SimulationResult r = simulate(s);
    ASSERT_FALSE(r.diverged);
    const auto a = average_acceleration(r, ts);
    const auto k0 = static_cast<std::size_t>(std::llround(0.05 / ts));
    double scale = 0.0;
    for (double v : a) scale = std::max(scale, std::abs(v));
    ASSERT_GT(scale, 1e3);
    double a_exp = 0.0, qdd_prev = 0.0, td_prev = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double qdd = r.samples[k].controller.qdd_des;
      const double td = k >= k0 ? 0.2 : 0.0;
      a_exp = (1.0 - x) * a_exp + al * (1.0 + g * ts) * qdd - al * qdd_prev - (td - td_prev) / jm;
      ASSERT_NEAR(a[k], a_exp, 1e-9 * scale) << "x=" << x << " k=" << k;
      qdd_prev = qdd;
      td_prev = td;
    }
    // The first sample isolates the direct feedthrough α(1+gT_s): a[0] = α(1+gT_s)·q̈_des[0].
    EXPECT_NEAR(a[0], al * (1.0 + g * ts) * r.samples[0].controller.qdd_des, 1e-9 * scale);
  }
}

// time_aligned: w[k] uses I[k−1], L_i(z) = x/((1+gT_s)(z−1)), hence
//   S_i(z) = (1+gT_s)(z−1)/((1+gT_s)(z−1) + x): a[k] = −(τ/J_m)·(1 − x/(1+gT_s))^(k−k0).
TEST(DobInnerLoop, TimeAlignedLoopGainIsXOverOnePlusGTs) {
  for (const InnerCase c : {InnerCase{1000, 1.0, 0.25}, InnerCase{15000, 1.0, 0.25}, InnerCase{3000, 0.5, 0.3},
                            InnerCase{25000, 1.0, 0.25}}) {
    const Scenario s = disturbance_only(c.g, c.alpha, c.ktn, "time_aligned");
    ASSERT_EQ(s.controller.dob_variant, DobVariant::time_aligned);
    const double ts = s.sample_time, jm = s.plant.inertia;
    const double x = c.alpha * c.g * ts;
    const double pole = 1.0 - x / (1.0 + c.g * ts);
    const SimulationResult r = simulate(s);
    ASSERT_FALSE(r.diverged);
    const auto a = average_acceleration(r, ts);
    const auto k0 = static_cast<std::size_t>(std::llround(kStepTime / ts));
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double closed = k >= k0 ? -(kTorque / jm) * std::pow(pole, static_cast<double>(k - k0)) : 0.0;
      ASSERT_NEAR(a[k], closed, 1e-9) << "x=" << x << " k=" << k;
    }
  }
}

TEST(DobInnerLoop, OffVariantGivesNoEstimateAndFullDisturbance) {
  const Scenario s = disturbance_only(1000, 1.0, 0.25, "off");
  const SimulationResult r = simulate(s);
  const auto a = average_acceleration(r, s.sample_time);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(r.samples[k].controller.tau_hat, 0.0);
    EXPECT_NEAR(a[k], k >= 100 ? -kTorque / s.plant.inertia : 0.0, 1e-9);
  }
}

// Direct unit checks of dob_estimate against the formulas in dob.hpp.
TEST(DobEstimate, PaperClosedFormEqualsSolvedAlgebraicLoop) {
  const DobParams p{DobVariant::paper, 800.0, 0.002, 0.3, 1e-3};
  DobState s;
  double tau_prev = 0.0, v_prev = 0.0;
  const double vs[] = {0.5, 1.2, -0.3, 2.0};
  const double qdds[] = {10.0, -4.0, 7.0, 0.5};
  for (int k = 0; k < 4; ++k) {
    const double got = dob_estimate(p, s, vs[k], qdds[k]);
    // Solve τ̂ = (τ̂_prev + gT·w)/(1+gT), w = K_n·I − J_n·dv/T, I = (J_n·q̈_des + τ̂)/K_n, for τ̂.
    const double gts = p.bandwidth * p.sample_time;
    const double dv = vs[k] - v_prev;
    // τ̂(1+gT) = τ̂_prev + gT(J_n q̈ + τ̂ − J_n dv/T)  =>  τ̂ = τ̂_prev + gT·J_n(q̈ − dv/T)
    const double expect = tau_prev + gts * p.nominal_inertia * (qdds[k] - dv / p.sample_time);
    EXPECT_NEAR(got, expect, 1e-12);
    const double current = (p.nominal_inertia * qdds[k] + got) / p.nominal_torque_constant;
    const double w = p.nominal_torque_constant * current - p.nominal_inertia * dv / p.sample_time;
    EXPECT_NEAR(got, (tau_prev + gts * w) / (1.0 + gts), 1e-12);
    tau_prev = got;
    v_prev = vs[k];
  }
}

TEST(DobEstimate, TimeAlignedUsesPreviousCurrent) {
  const DobParams p{DobVariant::time_aligned, 500.0, 0.004, 0.2, 1e-3};
  DobState s;
  dob_remember_current(s, 3.0);
  s.v_prev = 1.0;
  s.tau_hat = 0.1;
  const double got = dob_estimate(p, s, 1.5, 123.0);  // q̈_des must not matter
  const double w = 0.2 * 3.0 - 0.004 * 0.5 / 1e-3;
  EXPECT_NEAR(got, (0.1 + 0.5 * w) / 1.5, 1e-15);
  EXPECT_EQ(s.v_prev, 1.5);
}
