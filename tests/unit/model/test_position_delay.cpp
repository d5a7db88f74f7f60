// plant.sensor.position_delay (position_delay.hpp): the paper's z^−d·L_o. The analysis' closed
// loop has exactly the roots of 1 + z^−d·C·C_i·G_P (built here from the paper's Eq. 15 transfer
// functions, not from the code under test); its L_o at the position break is z^−d·L_o; and
// `simulate` of the linear loop follows the analysis' state-space difference equation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/delayed_loop.hpp"
#include "core/analysis/frequency_response.hpp"
#include "core/scenario/config.hpp"
#include "core/model/position_delay.hpp"
#include "core/runtime/simulator.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::analysis;

namespace {

using Poly = std::vector<double>;  // lowest degree first

Poly mul(const Poly& a, const Poly& b) {
  Poly c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}
Poly add(Poly a, const Poly& b) {
  if (b.size() > a.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
  return a;
}

// Roots of a polynomial by the eigenvalues of its companion matrix (nonzero roots only).
std::vector<std::complex<double>> roots(Poly c) {
  while (c.size() > 1 && c.back() == 0.0) c.pop_back();
  const int n = static_cast<int>(c.size()) - 1;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) m(i, i - 1) = 1.0;
  for (int i = 0; i < n; ++i) m(i, n - 1) = -c[i] / c[n];
  Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  std::vector<std::complex<double>> r;
  for (int i = 0; i < n; ++i)
    if (std::abs(es.eigenvalues()(i)) > 1e-9) r.push_back(es.eigenvalues()(i));
  return r;
}

double set_distance(const std::vector<std::complex<double>>& a, const std::vector<std::complex<double>>& b) {
  double worst = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    const auto& from = pass ? b : a;
    const auto& to = pass ? a : b;
    for (const auto& x : from) {
      double best = 1e9;
      for (const auto& y : to) best = std::min(best, std::abs(x - y));
      worst = std::max(worst, best);
    }
  }
  return worst;
}

LoopParams fig5(double alpha, int d, double f = 0.0) {
  LoopParams p;
  p.sample_time = 1e-3;
  p.alpha = alpha;
  p.dob_bandwidth = 750;
  p.kp = 1000;
  p.kd = 250;
  p.position_delay = SampleDelay{d, f};
  return p;
}

// The paper's Eq. 15 with the position feedback d samples old:
//   1 + z^−d·C(z)·C_i(z)·G_P(z) = 0,  C = (K_P·T·z + K_D(z−1))/(T·z),
//   C_i = α((1+gT)z − 1)/(z − (1−x)),  G_P = T²/2·(z+1)/(z−1)²
// ⇔ z^d·T·z·(z − (1−x))·(z−1)² + α·T²/2·(K_P·T·z + K_D(z−1))·((1+gT)z − 1)·(z+1) = 0.
Poly paper_characteristic(const LoopParams& p, int d) {
  const double t = p.sample_time, x = p.x(), g = p.dob_bandwidth;
  Poly zd(static_cast<std::size_t>(d) + 1, 0.0);
  zd[static_cast<std::size_t>(d)] = 1.0;
  const Poly den = mul(mul(mul(zd, {0.0, t}), {-(1.0 - x), 1.0}), mul({-1.0, 1.0}, {-1.0, 1.0}));
  const Poly num = mul(mul({-p.kd, p.kp * t + p.kd}, {-1.0, 1.0 + g * t}), {1.0, 1.0});
  Poly scaled = num;
  for (double& c : scaled) c *= p.alpha * t * t / 2.0;
  return add(den, scaled);
}

}  // namespace

TEST(PositionDelayLine, ReturnsTheValueOfDSamplesAgoAndTheInitialBeforeStart) {
  PositionDelayLine line(PositionDelayParams{2, 0.0}, 0.5);
  EXPECT_EQ(line.sample(1.0), 0.5);
  EXPECT_EQ(line.sample(2.0), 0.5);
  EXPECT_EQ(line.sample(3.0), 1.0);
  EXPECT_EQ(line.sample(4.0), 2.0);
  PositionDelayLine none(PositionDelayParams{0, 0.25}, 0.0);
  EXPECT_EQ(none.sample(7.0), 7.0);
  EXPECT_DOUBLE_EQ(none.partial_offset(), 0.75);
}

TEST(PositionDelay, ClosedLoopPolesAreTheRootsOfThePapersDelayedCharacteristicPolynomial) {
  for (double alpha : {1.0, 0.3, 2.5}) {
    for (int d : {0, 1, 2, 3}) {
      const LoopParams p = fig5(alpha, d);
      const auto expected = roots(paper_characteristic(p, d));
      ASSERT_EQ(expected.size(), static_cast<std::size_t>(4 + d));
      const auto poles = outer_poles(p);
      EXPECT_EQ(poles.size(), expected.size()) << "alpha " << alpha << " d " << d;
      EXPECT_LT(set_distance(poles, expected), 1e-9) << "alpha " << alpha << " d " << d;
    }
  }
  // The delay changes the poles (not only their number).
  EXPECT_GT(set_distance(outer_poles(fig5(1.0, 3)), outer_poles(fig5(1.0, 0))), 1e-2);
}

TEST(PositionDelay, PositionBreakLoopGainIsZToTheMinusDTimesTheLoopGain) {
  for (int d : {1, 2, 3}) {
    const LoopParams p = fig5(1.0, d);
    const Response l = loop_gain(compose_loop(p, LoopBreak::position));
    const double t = p.sample_time, x = p.x(), g = p.dob_bandwidth;
    for (double theta : {0.01, 0.3, 1.0, 2.5}) {
      const std::complex<double> z = std::polar(1.0, theta);
      const auto c = p.kp + p.kd * (z - 1.0) / (t * z);
      const auto ci = p.alpha * ((1.0 + g * t) * z - 1.0) / (z - (1.0 - x));
      const auto gp = t * t / 2.0 * (z + 1.0) / ((z - 1.0) * (z - 1.0));
      const auto expected = std::pow(z, -d) * c * ci * gp;
      EXPECT_LT(std::abs(l(theta) - expected), 1e-9 * std::abs(expected)) << d << " " << theta;
    }
  }
}

TEST(PositionDelay, FractionalDelayDenseAndStructuralLoopsAgree) {
  // The position delay lives in the core of the structural form; with a long loop delay both
  // forms must still give the same poles and stability verdict.
  for (double loop : {0.0, 0.4, 9.6}) {
    for (double f : {0.3, 0.75}) {
      LoopParams p = fig5(1.0, 1, f);
      p.delay_samples = loop;
      const PlantModel plant = plant_model(p, true);
      // (|p| > 1e-6: a defective double zero eigenvalue comes out of the dense solver as ±3e-8)
      auto nonzero = [](std::vector<Pole> v) {
        v.erase(std::remove_if(v.begin(), v.end(), [](const Pole& z) { return std::abs(z) < 1e-6; }), v.end());
        return v;
      };
      const auto dense = nonzero(significant_poles(compose_loop(p, LoopBreak::none, plant).A));
      const auto structural = nonzero(delayed_poles(compose_delayed(p, LoopBreak::none, plant)));
      EXPECT_LT(set_distance(dense, structural), 1e-7) << loop << " " << f;
      EXPECT_EQ(is_stable(dense), is_stable(compose_delayed(p, LoopBreak::none, plant))) << loop << " " << f;
      const auto dense_l = loop_gain(compose_loop(p, LoopBreak::position, plant));
      const auto struct_l = loop_gain(p, LoopBreak::position, plant);
      for (double theta : {0.05, 0.7, 2.0}) EXPECT_LT(std::abs(dense_l(theta) - struct_l(theta)), 1e-9 * std::abs(dense_l(theta)));
    }
  }
  // α = 2.5 (x = 1.875, inner pole −0.875: a Nyquist-rate mode, which a delay δ turns by −π·δ,
  // period 2 in δ): 1 and 2 samples are stable, 1.5 is not (checked against simulate below).
  EXPECT_TRUE(is_stable(outer_poles(fig5(2.5, 1))));
  EXPECT_TRUE(is_stable(outer_poles(fig5(2.5, 2))));
  EXPECT_NEAR(max_modulus(outer_poles(fig5(2.5, 1, 0.5))), 1.186, 1e-3);
}

// simulate of the linear loop (no friction/load, q_ref ≡ 0, q(0) = q0) against the analysis'
// closed-loop difference equation x[k+1] = A·x[k] from the state x[0] = [q0, 0 | 0.. | q0.. | 0..]
// (controller memory zero, the position chain holding q(t < 0) = q0, no command in the delay line).
TEST(PositionDelay, SimulateOfALinearLoopFollowsTheAnalysisDifferenceEquation) {
  struct Case {
    int d;
    double f;
    double loop_fraction;
    double alpha = 1.0;
  };
  for (const Case c : {Case{1, 0.0, 0.0}, Case{2, 0.3, 0.0}, Case{2, 0.3, 0.4}, Case{0, 0.75, 0.4}, Case{3, 0.2, 0.9},
                       Case{1, 0.5, 0.0, 2.5}, Case{1, 0.3, 0.4, 2.5}}) {
    const std::string pd = "{samples: " + std::to_string(c.d) + ", fraction: " + std::to_string(c.f) + "}";
    const Scenario s = test::paper_scenario(
        "fig5.yaml", {"plant.initial.position=0.1", "controller.reference.amplitude=0", "duration=1.5",
                      "controller.alpha=" + std::to_string(c.alpha), "divergence_bound=1e12",
                      "plant.sensor.position_delay=" + pd,
                      "network.command_delay.fraction=" + std::to_string(c.loop_fraction)});
    ASSERT_EQ(s.plant.sensor.position_delay.samples, c.d);
    const SimulationResult sim = simulate(s);
    const LoopParams p = LoopParams::from(s);
    const PlantModel plant = plant_model(p, true);
    const DiscreteSystem sys = compose_loop(p, LoopBreak::none, plant);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
    x(0) = 0.1;
    const int p0 = plant.size + 3;  // after x_p and the controller's e[k−1], v[k−1], τ̂
    for (int i = 0; i < plant.position_states(); ++i) x(p0 + i) = 0.1;
    double worst = 0.0, largest = 0.0;
    for (const SampleRecord& r : sim.samples) {
      // Up to |q| = 1e6 rad: beyond, the plant rejects the controller's absurd currents (§3).
      if (largest > 1e6) break;
      largest = std::max(largest, std::abs(x(0)));
      worst = std::max(worst, std::abs(r.plant.q - x(0)) / std::max(1.0, largest));  // relative to the size so far
      x = sys.A * x;
    }
    if (c.alpha == 1.0) {
      EXPECT_EQ(sim.samples.size(), 1500u);
    }
    EXPECT_GT(sim.samples.size(), 100u);
    EXPECT_LT(worst, 1e-9) << pd << " loop fraction " << c.loop_fraction << " alpha " << c.alpha;
    if (c.alpha == 2.5 && c.f == 0.5) {
      EXPECT_GT(largest, 1e6);  // the predicted instability, observed
    }
    // The controller saw the delayed position: q_meas[k] = q(t_k − (d+f)·T_s) ≠ q[k].
    EXPECT_GT(std::abs(sim.samples[50].plant.q_meas - sim.samples[50].plant.q), 1e-6);
  }
}

TEST(PositionDelay, WholeSamplesShowTheTruePositionDSamplesAgo) {
  const Scenario s = test::paper_scenario("fig5.yaml", {"plant.sensor.position_delay.samples=3"});
  const SimulationResult sim = simulate(s);
  for (std::size_t k = 3; k < 200; ++k) ASSERT_EQ(sim.samples[k].plant.q_meas, sim.samples[k - 3].plant.q) << k;
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(sim.samples[k].plant.q_meas, 0.0);
  // The velocity the DOb sees is current.
  for (std::size_t k = 0; k < 200; ++k) ASSERT_EQ(sim.samples[k].plant.v_meas, sim.samples[k].plant.qdot) << k;
}

TEST(PositionDelay, ConfigRejectsOutOfRangeValuesNamingFileLineAndKey) {
  const std::string base =
      "name: t\nduration: 1.0\nsample_time: 1.0e-3\nplant:\n  inertia: 0.003\n  torque_constant: 0.25\n  sensor:\n"
      "    position_delay: {samples: SAMPLES, fraction: FRACTION}\ncontroller:\n  alpha: 1.0\n"
      "  nominal_torque_constant: 0.25\n  dob: {bandwidth: 750.0}\n  pd: {kp: 1000.0, kd: 250.0}\n";
  auto text = [&](const std::string& samples, const std::string& fraction) {
    std::string t = base;
    t.replace(t.find("SAMPLES"), 7, samples);
    t.replace(t.find("FRACTION"), 8, fraction);
    return t;
  };
  const Scenario ok = load_scenario_from_string(text("2", "0.25"), "pd.yaml");
  EXPECT_EQ(ok.plant.sensor.position_delay.samples, 2);
  EXPECT_EQ(ok.plant.sensor.position_delay.fraction, 0.25);
  for (const auto& [samples, fraction, key] :
       {std::tuple<std::string, std::string, std::string>{"-1", "0", "plant.sensor.position_delay.samples"},
        {"101", "0", "plant.sensor.position_delay.samples"},
        {"1.5", "0", "plant.sensor.position_delay.samples"},
        {"1", "1.0", "plant.sensor.position_delay.fraction"},
        {"1", "-0.1", "plant.sensor.position_delay.fraction"}}) {
    try {
      load_scenario_from_string(text(samples, fraction), "pd.yaml");
      ADD_FAILURE() << samples << " " << fraction << " accepted";
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("pd.yaml:8"), std::string::npos) << m;
      EXPECT_NE(m.find(key), std::string::npos) << m;
    }
  }
  try {
    load_scenario_from_string(text("1", "0") + "", "pd.yaml", {"plant.sensor.position_delay.bogus=1"});
    ADD_FAILURE() << "unknown key accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("plant.sensor.position_delay.bogus"), std::string::npos) << e.what();
  }
}
