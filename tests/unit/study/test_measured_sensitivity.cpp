// Measured sensitivities (core/study/measured_sensitivity.hpp) from simulate runs with a
// multisine load, against the analysis and the closed forms of docs/design.md §2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <nlohmann/json.hpp>
#include <numbers>

#include "core/study/measured_sensitivity.hpp"
#include "core/scenario/config.hpp"
#include "core/model/disturbance.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/simulator.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::analysis;
using doblab::test::paper;

namespace {

// Fig. 5's loop (g = 750 rad/s, T_s = 1 ms): x = 0.75·α.
std::string alpha_for(double x) {
  char t[64];
  std::snprintf(t, sizeof t, "%.17g", x / 0.75);
  return t;
}

Scenario fig4(double x, std::vector<std::string> more = {}) {
  more.push_back("controller.alpha=" + alpha_for(x));
  return load_scenario(paper("fig4_measured.yaml"), more);
}

RunSignals signals_of(const Scenario& s) {
  const SimulationResult r = simulate(s, true);
  RunSignals sig;
  for (const auto& row : trajectory_rows(r)) {
    sig.q.push_back(row.q);
    sig.tau_dis.push_back(row.tau_dis);
    sig.qdot.push_back(row.qdot);
    sig.current.push_back(row.current);
    sig.qdd_des.push_back(row.qdd_des);
  }
  return sig;
}

double rel(std::complex<double> a, std::complex<double> b) { return std::abs(a - b) / std::abs(b); }

// Eq. 7: S_i(z) = (z − 1)/(z − (1 − x)) (paper variant, ideal velocity, no delay).
std::complex<double> si_closed(double x, double theta) {
  const std::complex<double> z = std::polar(1.0, theta);
  return (z - 1.0) / (z - (1.0 - x));
}

}  // namespace

TEST(MeasuredSensitivity, ToneCoefficientsOfACosineOverWholePeriods) {
  const std::int64_t n = 50;
  std::vector<double> x(400);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = 0.3 * std::cos(2 * std::numbers::pi * 7 * k / n + 0.4) + 0.1;
  // 3 periods from sample 37 (not a period start: the phase stays absolute)
  const auto c = tone_coefficients(x, 37, 3, n, {7, 8, 25});
  EXPECT_NEAR(std::abs(c[0]), 0.3 * 150 / 2, 1e-10);
  EXPECT_NEAR(std::arg(c[0]), 0.4, 1e-12);
  EXPECT_LT(std::abs(c[1]), 1e-11);
  EXPECT_LT(std::abs(c[2]), 1e-11);
  EXPECT_THROW(tone_coefficients(x, 300, 3, n, {7}), std::invalid_argument);
}

TEST(MeasuredSensitivity, FeedforwardIsTheDobPathFromQddDes) {
  const double ts = 1e-3, g = 750, jn = 0.002, kn = 0.25;
  const DobParams paper_dob{DobVariant::paper, g, jn, kn, ts};
  for (double th : {0.01, 0.7, 3.1}) {
    const std::complex<double> z = std::polar(1.0, th);
    // τ̂ = g·J_mn·T_s·z/(z−1)·q̈_des with v ≡ 0: F = (J_mn/K_τn)·((1 + gT_s)z − 1)/(z − 1)
    const std::complex<double> f = jn / kn * ((1.0 + g * ts) * z - 1.0) / (z - 1.0);
    EXPECT_LT(rel(dob_feedforward(paper_dob, th), f), 1e-12) << th;
    EXPECT_LT(rel(dob_feedforward(DobParams{DobVariant::off, g, jn, kn, ts}, th), jn / kn), 1e-14);
  }
  // D(z) of a 1.25-sample delay: z^−1·(0.75 + 0.25·z^−1)
  const std::complex<double> z = std::polar(1.0, 0.9);
  EXPECT_LT(rel(interval_delay(1.25, 0.9), (0.75 + 0.25 / z) / z), 1e-14);
}

TEST(MeasuredSensitivity, MultisineIsHeldPerSampleWithSchroederPhases) {
  const Scenario s = fig4(0.5);
  const auto& m = s.plant.disturbance.multisine;
  ASSERT_EQ(m.period_samples, 200);
  ASSERT_EQ(m.harmonics.size(), 14u);
  EXPECT_EQ(m.harmonics.front(), 1);
  EXPECT_EQ(m.harmonics.back(), 100);  // the Nyquist tone
  for (std::size_t i = 1; i < m.harmonics.size(); ++i) EXPECT_GT(m.harmonics[i], m.harmonics[i - 1]);
  EXPECT_EQ(m.phases.back(), 0.0);
  EXPECT_NEAR(m.phases[1], std::remainder(-std::numbers::pi * 2.0 / 14.0, 2 * std::numbers::pi), 1e-15);
  double v = 0.0;
  for (std::size_t i = 0; i < m.harmonics.size(); ++i) v += std::cos(2 * std::numbers::pi * m.harmonics[i] * 37 / 200.0 + m.phases[i]);
  EXPECT_NEAR(multisine_sample(m, 237), 0.01 * v, 1e-15);  // periodic in N
  EXPECT_EQ(multisine_load(m, 0.237), multisine_sample(m, 237));
  EXPECT_EQ(multisine_load(m, 0.2379), multisine_sample(m, 237));  // held on [t_k, t_k+1)
  MultisineLoad late = m;
  late.start = 0.5;
  EXPECT_EQ(multisine_sample(late, 499), 0.0);
  EXPECT_NE(multisine_sample(late, 500), 0.0);
  // the recorded load is the multisine (no friction, no steps)
  const RunSignals sig = signals_of(load_scenario(paper("fig4_measured.yaml"), {"duration=0.05"}));
  for (std::size_t k = 0; k < sig.tau_dis.size(); ++k) EXPECT_EQ(sig.tau_dis[k], multisine_sample(m, static_cast<std::int64_t>(k)));
}

TEST(MeasuredSensitivity, LogSpacedHarmonics) {
  EXPECT_EQ(log_spaced_harmonics(1, 100), std::vector<int>{1});
  EXPECT_EQ(log_spaced_harmonics(3, 100), (std::vector<int>{1, 10, 100}));
  EXPECT_EQ(log_spaced_harmonics(5, 4), (std::vector<int>{1, 2, 3, 4}));
}

// The test: measured |S_i| within 5 % of the prediction at the tones for x = 0.5 and 1.5;
// for this linear loop it is in fact exact (1e-6), and so are T_i, S_o and the plant-input S.
TEST(MeasuredSensitivity, MatchesThePredictionAtXHalfAndOneAndAHalf) {
  for (double x : {0.5, 1.5}) {
    const Scenario s = fig4(x);
    const MeasuredSensitivity m = measure_sensitivity(s, s, signals_of(s));
    ASSERT_EQ(m.points.size(), 14u) << x;
    EXPECT_TRUE(m.exact);
    EXPECT_GE(m.periods, 2);
    for (const auto& p : m.points) {
      EXPECT_LT(std::abs(std::abs(p.s_i) / std::abs(p.s_i_pred) - 1.0), 0.05) << x << " " << p.frequency_hz;
      EXPECT_LT(rel(p.s_i, p.s_i_pred), 1e-6) << x << " " << p.frequency_hz;
      EXPECT_LT(rel(p.s_i_pred, si_closed(x, p.theta)), 1e-9);  // the analysis is Eq. 7
      EXPECT_LT(rel(p.t_i, p.t_i_pred), 1e-6) << x << " " << p.frequency_hz;
      EXPECT_LT(rel(p.s_o, p.s_o_pred), 1e-6) << x << " " << p.frequency_hz;
      EXPECT_LT(rel(p.s_in, p.s_in_pred), 1e-6) << x << " " << p.frequency_hz;
      EXPECT_NEAR(std::abs(p.s_i + p.t_i - 1.0), 0.0, 1e-8);  // velocity and current obey the plant
      EXPECT_LT(rel(p.s_in, p.s_i * p.s_o), 1e-12);
      EXPECT_NEAR(p.load_amplitude, 0.01, 1e-12);
    }
    // The waterbed: the largest tone is Nyquist, where ‖S_i‖∞ = 2/|x − 2| (Eq. 11).
    EXPECT_NEAR(m.s_i_peak.value, 2.0 / std::abs(x - 2.0), 1e-6);
    EXPECT_NEAR(m.s_i_peak.theta, std::numbers::pi, 1e-12);
    EXPECT_NEAR(m.s_i_peak_pred.value, 2.0 / std::abs(x - 2.0), 1e-9);
  }
}

// A wrong estimator fails: the plant-input ratio −Ū/T_d (which ignores the outer loop's share of
// the command) misses S_i by far more than 5 % at the low tones, where the PD loop acts; the DOb
// estimate over the load (τ̂/τ_d, T_i only with the outer loop open) by more than 1e-3 where the
// estimator is exact to 1e-6.
TEST(MeasuredSensitivity, EstimatorsThatIgnoreTheOuterLoopFail) {
  const Scenario s = fig4(0.5);
  const RunSignals sig = signals_of(s);
  const MeasuredSensitivity m = measure_sensitivity(s, s, sig);
  const auto td = tone_coefficients(sig.tau_dis, m.first_sample, m.periods, m.period_samples,
                                    s.plant.disturbance.multisine.harmonics);
  std::vector<double> tau_hat;
  const SimulationResult r = simulate(s, true);
  for (const auto& row : trajectory_rows(r)) tau_hat.push_back(row.tau_dis_hat);
  const auto th = tone_coefficients(tau_hat, m.first_sample, m.periods, m.period_samples,
                                    s.plant.disturbance.multisine.harmonics);
  const auto& p0 = m.points.front();  // 5 Hz
  EXPECT_LT(rel(p0.s_i, p0.s_i_pred), 1e-6);
  EXPECT_GT(std::abs(std::abs(p0.s_in) / std::abs(p0.s_i_pred) - 1.0), 0.05);
  EXPECT_GT(std::abs(std::abs(th[0] / td[0]) / std::abs(p0.t_i_pred) - 1.0), 1e-3);
  EXPECT_LT(rel(p0.t_i, p0.t_i_pred), 1e-6);
  // a record misaligned by one sample (load taken at t_{k−1}) fails at every tone above 100 Hz
  RunSignals shifted = sig;
  for (std::size_t k = shifted.tau_dis.size() - 1; k > 0; --k) shifted.tau_dis[k] = shifted.tau_dis[k - 1];
  const MeasuredSensitivity w = measure_sensitivity(s, s, shifted);
  for (const auto& p : w.points) {
    if (p.frequency_hz > 100) {
      EXPECT_GT(rel(p.s_i, p.s_i_pred), 0.05) << p.frequency_hz;
    }
  }
}

TEST(MeasuredSensitivity, ExactWithWholeDelaysAndSiWithAFraction) {
  // 1 sample of command delay: every break exact.
  {
    const Scenario s = fig4(0.5, {"network.command_delay.samples=1", "duration=10"});
    const MeasuredSensitivity m = measure_sensitivity(s, s, signals_of(s));
    EXPECT_TRUE(m.exact);
    for (const auto& p : m.points) {
      EXPECT_LT(rel(p.s_i, p.s_i_pred), 1e-6) << p.frequency_hz;
      EXPECT_LT(rel(p.s_o, p.s_o_pred), 1e-6) << p.frequency_hz;
      EXPECT_LT(rel(p.s_in, p.s_in_pred), 1e-6) << p.frequency_hz;
    }
    EXPECT_GT(m.s_i_peak_pred.value, 2.0 / 1.5 + 0.1);  // the delay raises the waterbed
  }
  // half a sample of state delay plus a digital velocity filter: S_i exact.
  {
    const Scenario s = fig4(0.5, {"network.state_delay.fraction=0.5", "plant.sensor.velocity_bandwidth=2000",
                                  "duration=10"});
    const MeasuredSensitivity m = measure_sensitivity(s, s, signals_of(s));
    for (const auto& p : m.points) EXPECT_LT(rel(p.s_i, p.s_i_pred), 1e-6) << p.frequency_hz;
    // S_o and S_in are about 5 % off with a fractional delay: not exact, and the error is shown.
    EXPECT_FALSE(m.exact);
    EXPECT_LT(m.errors.s_i, 1e-9);
    EXPECT_GT(m.errors.s_o, 0.01);
    EXPECT_GT(m.errors.s_in, 0.01);
    EXPECT_NE(m.notes.back().find("off the prediction by more than 1e-06"), std::string::npos) << m.notes.back();
  }
}

// Viscous friction b·q̇ is in G_P: the estimator takes the load as tau_dis − b·q̇ and the net
// input torque as J_m·Δq̇/T_s + b·Δq/T_s; every break is then exact (without it 0.13 % off).
TEST(MeasuredSensitivity, ExactWithViscousFriction) {
  const Scenario s = fig4(0.75, {"plant.disturbance.friction.viscous=0.002", "duration=10"});
  const MeasuredSensitivity m = measure_sensitivity(s, s, signals_of(s));
  EXPECT_TRUE(m.exact) << (m.notes.empty() ? "" : m.notes.back());
  EXPECT_LT(std::max({m.errors.s_i, m.errors.t_i, m.errors.s_o, m.errors.s_in}), 1e-9);
}

TEST(MeasuredSensitivity, OuterLoopOpenMeasuresSiDirectly) {
  const Scenario s = fig4(1.5, {"controller.pd.kp=0", "controller.pd.kd=0", "duration=1"});
  const MeasuredSensitivity m = measure_sensitivity(s, s, signals_of(s));
  for (const auto& p : m.points) {
    EXPECT_LT(rel(p.s_i, si_closed(1.5, p.theta)), 1e-6) << p.frequency_hz;
    EXPECT_LT(std::abs(p.s_o - 1.0), 1e-12);
    EXPECT_LT(rel(p.s_in, p.s_i), 1e-12);
  }
}

TEST(MeasuredSensitivity, ClearErrors) {
  const Scenario none = load_scenario(paper("fig5.yaml"));
  RunSignals sig;
  sig.tau_dis.assign(10, 0.0);
  sig.qdot = sig.current = sig.qdd_des = sig.tau_dis;
  EXPECT_THROW(measure_sensitivity(none, none, sig), std::invalid_argument);
  const Scenario s = fig4(0.5, {"duration=0.5"});
  try {
    measure_sensitivity(s, s, signals_of(s));
    FAIL() << "a record shorter than settling + one period must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("too short"), std::string::npos) << e.what();
  }
  const Scenario unstable = fig4(2.2, {"duration=0.5"});
  EXPECT_THROW(measure_sensitivity(unstable, unstable, sig), std::invalid_argument);
}

TEST(MeasuredSensitivity, ConfigIsStrict) {
  auto error_of = [](const std::vector<std::string>& o) {
    try {
      load_scenario(paper("fig4_measured.yaml"), o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // 1/(3 Hz · 1 ms) = 333.3 samples: not a whole period
  std::string e = error_of({"plant.disturbance.multisine.base_frequency=3"});
  EXPECT_NE(e.find("plant.disturbance.multisine.base_frequency"), std::string::npos) << e;
  EXPECT_NE(e.find("whole number of samples"), std::string::npos) << e;
  e = error_of({"plant.disturbance.multisine.harmonics=[1, 101]"});
  EXPECT_NE(e.find("tones"), std::string::npos) << e;  // both given
  e = error_of({"plant.disturbance.multisine.tones=null", "plant.disturbance.multisine.harmonics=[1, 101]"});
  EXPECT_NE(e.find("harmonics[1]: expected an integer in [1, 100]"), std::string::npos) << e;
  e = error_of({"plant.disturbance.multisine.tones=null", "plant.disturbance.multisine.harmonics=[2, 2]"});
  EXPECT_NE(e.find("listed twice"), std::string::npos) << e;
  e = error_of({"plant.disturbance.multisine.amplitude=-1"});
  EXPECT_NE(e.find("multisine.amplitude"), std::string::npos) << e;
  e = error_of({"plant.disturbance.multisine.phase=zero"});
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  e = error_of({"plant.disturbance.multisine.base_frequency=600"});  // above Nyquist
  EXPECT_NE(e.find("base_frequency"), std::string::npos) << e;
  // in a file: file:line: key
  const std::string yaml = "name: t\nduration: 1.0\nsample_time: 1.0e-3\nplant:\n  inertia: 0.003\n  torque_constant: 0.25\n"
                           "  disturbance:\n    multisine: {amplitude: 0.1, base_frequency: 5.0, harmonics: [1, 300]}\n";
  try {
    load_scenario_from_string(yaml, "bad.yaml");
    FAIL() << "harmonic 300 > N/2 = 100 must be refused";
  } catch (const ConfigError& err) {
    e = err.what();
  }
  EXPECT_NE(e.find("bad.yaml:8"), std::string::npos) << e;
  EXPECT_NE(e.find("plant.disturbance.multisine.harmonics[1]: expected an integer in [1, 100], got '300'"), std::string::npos) << e;
  // the resolved scenario (scenario.resolved.yaml) loads back to the same multisine
  const Scenario s = load_scenario(paper("fig4_measured.yaml"), {"plant.disturbance.multisine.phases=zero"});
  const Scenario back = load_scenario_from_string(resolved_yaml(s), "resolved");
  EXPECT_EQ(back.plant.disturbance.multisine.harmonics, s.plant.disturbance.multisine.harmonics);
  EXPECT_EQ(back.plant.disturbance.multisine.period_samples, 200);
  EXPECT_FALSE(back.plant.disturbance.multisine.schroeder);
  const Scenario off = load_scenario_from_string(resolved_yaml(load_scenario(paper("fig5.yaml"))), "resolved");
  EXPECT_FALSE(off.plant.disturbance.multisine.active());
}

// End to end: doblab simulate, then doblab analyze --measured --json (x = 0.5 and 1.5).
TEST(MeasuredSensitivity, CliSimulateThenAnalyzeMeasured) {
  for (double x : {0.5, 1.5}) {
    doblab::test::TempDir dir;
    const std::string alpha = "--set controller.alpha=" + alpha_for(x);
    const std::string cfg = paper("fig4_measured.yaml");
    auto r = doblab::test::run_command("timeout 120 " + doblab::test::doblab_bin() + " simulate " + cfg + " " + alpha +
                                       " --out " + dir.str() + "/run");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = doblab::test::run_command("timeout 120 " + doblab::test::doblab_bin() + " analyze " + cfg + " " + alpha +
                                  " --measured " + dir.str() + "/run --json");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // stdout is the JSON; the stderr lines (merged by run_command) carry no braces
    const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{'), r.output.rfind('}') - r.output.find('{') + 1));
    ASSERT_EQ(j["points"].size(), 14u);
    for (const auto& p : j["points"]) {
      const double pred = p["S_i"]["predicted"], meas = p["S_i"]["measured"];
      EXPECT_LT(std::abs(meas / pred - 1.0), 0.05) << x << " " << p["frequency_hz"];
    }
    EXPECT_NEAR(j["peaks"]["S_i"]["measured"].get<double>(), 2.0 / std::abs(x - 2.0), 1e-6);
    EXPECT_NEAR(j["peaks"]["S_i"]["measured_hz"].get<double>(), 500.0, 1e-6);
    EXPECT_TRUE(std::filesystem::exists(dir.str() + "/run/measured_sensitivity.csv"));
    // a run without a multisine is refused with exit 2
    if (x == 0.5) {
      r = doblab::test::run_command("timeout 120 " + doblab::test::doblab_bin() + " simulate " + paper("fig5.yaml") +
                                    " --out " + dir.str() + "/plain");
      ASSERT_EQ(r.exit_code, 0) << r.output;
      r = doblab::test::run_command("timeout 120 " + doblab::test::doblab_bin() + " analyze " + paper("fig5.yaml") +
                                    " --measured " + dir.str() + "/plain");
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find("no multisine"), std::string::npos) << r.output;
    }
  }
}
