// loop_model: the composed state space reproduces doblab::simulate and Eq. 15's poles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/analysis/continuous.hpp"
#include "core/analysis/loop_model.hpp"
#include "core/scenario/config.hpp"
#include "core/runtime/simulator.hpp"

using namespace doblab;
using namespace doblab::analysis;

namespace {

Scenario fig5(const std::vector<std::string>& overrides = {}) {
  return load_scenario(std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig5.yaml", overrides);
}

// Simulated q[k] (unit step reference from q = 0) against the free response of the closed-loop
// state space from the shifted initial state q' = q − 1 = −1 (e[−1] = 0, τ̂ = 0, delay line 0).
double max_trajectory_difference(const Scenario& s, int samples) {
  const LoopParams p = LoopParams::from(s);
  const DiscreteSystem sys = compose_loop(p, LoopBreak::none);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
  x(0) = -1.0;
  const int np = 2 + (p.analog_filter() ? 1 : 0);
  if (p.derivative_on == DerivativeOn::measurement) x(np) = -1.0;  // q[−1] = q[0]
  Scenario shorter = s;
  shorter.duration = samples * s.sample_time;
  const SimulationResult r = simulate(shorter);
  double worst = 0.0;
  for (int k = 0; k < samples; ++k) {
    worst = std::max(worst, std::abs(r.samples[static_cast<std::size_t>(k)].plant.q - (1.0 + x(0))));
    x = sys.A * x;
  }
  return worst;
}

}  // namespace

TEST(AnalysisLoopModel, ReproducesSimulationForEveryBlockVariant) {
  const std::vector<std::vector<std::string>> cases = {
      {},
      {"network.command_delay.samples=1"},
      {"network.command_delay.fraction=0.5"},
      {"network.state_delay.samples=1", "network.state_delay.fraction=0.3", "network.command_delay.fraction=0.4"},
      {"controller.dob.variant=time_aligned"},
      {"controller.dob.variant=off", "controller.pd.kd=50"},
      {"controller.pd.derivative_on=measurement"},
      {"plant.sensor.velocity_bandwidth=2000", "plant.sensor.velocity_filter=digital"},
      {"plant.sensor.velocity_bandwidth=2000", "plant.sensor.velocity_filter=analog"},
      {"plant.sensor.velocity_bandwidth=2000", "plant.sensor.velocity_filter=analog",
       "network.command_delay.fraction=0.25", "controller.dob.variant=time_aligned"},
      {"plant.disturbance.friction.viscous=0.3"},  // b/J_m = 100 1/s: in G_P
      {"plant.disturbance.friction.viscous=0.3", "plant.sensor.velocity_bandwidth=2000",
       "plant.sensor.velocity_filter=analog", "network.command_delay.fraction=0.4"},
  };
  for (const auto& o : cases) {
    std::vector<std::string> ov = o;
    ov.push_back("controller.alpha=0.5");
    const Scenario s = fig5(ov);
    EXPECT_LT(max_trajectory_difference(s, 300), 1e-9) << (o.empty() ? "base" : o.front());
  }
}

TEST(AnalysisLoopModel, OuterPolesAreTheRootsOfEq15) {
  struct Case {
    double ts, alpha, g, kp, kd;
  };
  for (const Case& c : {Case{1e-3, 1.0, 750, 1000, 250}, Case{1e-4, 1.0, 1000, 1000, 25}, Case{1e-3, 0.01, 750, 1000, 250},
                        Case{1e-4, 0.05, 1000, 1000, 25}}) {
    LoopParams p;
    p.sample_time = c.ts;
    p.alpha = c.alpha;
    p.dob_bandwidth = c.g;
    p.kp = c.kp;
    p.kd = c.kd;
    // 2T_s·z·(z − (1 − x))(z − 1)² + (K_P·T_s·z + K_D(z − 1))·α((1 + gT_s)z − 1)·T_s²(z + 1) = 0
    const double t = c.ts;
    const double x = p.x();
    const double a = c.alpha;
    const double b0 = c.kp * t + c.kd;
    const double b1 = -c.kd;
    const double d0 = a * (1 + c.g * t) * t * t;
    const double d1 = -a * t * t;
    // (b0 z + b1)(d0 z + d1)(z + 1)
    const double m2 = b0 * d0, m1 = b0 * d1 + b1 * d0, m0 = b1 * d1;
    std::vector<double> poly{2 * t, 2 * t * (-(1 - x) - 2), 2 * t * (1 + 2 * (1 - x)), 2 * t * (-(1 - x)), 0.0};
    poly[1] += m2;
    poly[2] += m2 + m1;
    poly[3] += m1 + m0;
    poly[4] += m0;
    auto expected = continuous::polynomial_roots(poly);
    auto got = outer_poles(p);
    ASSERT_EQ(got.size(), expected.size());
    for (const auto& e : expected) {
      double best = 1e9;
      for (const auto& g : got) best = std::min(best, std::abs(g - e));
      EXPECT_LT(best, 1e-9) << e;
    }
  }
}

TEST(AnalysisLoopModel, PlantInputGainMarginsAreTheAlphaInterval) {
  // Scaling the loop at the plant input scales K_τ/J_m, i.e. α: the input-break gain margins are
  // the ends of the stable α interval relative to the configured α.
  LoopParams p;
  p.sample_time = 1e-3;
  p.alpha = 1.0;
  p.dob_bandwidth = 750;
  p.kp = 1000;
  p.kd = 250;
  const auto grid = frequency_grid(1e-6);
  const Margins m = loop_margins(loop_gain(compose_loop(p, LoopBreak::plant_input)), grid);
  ASSERT_TRUE(m.gain_margin && m.gain_margin_lower);
  EXPECT_NEAR(*m.gain_margin, 2.0 / (p.x()), 1e-9);  // x·k = 2
  p.alpha = *m.gain_margin_lower * (1 + 1e-6);
  EXPECT_TRUE(is_stable(outer_poles(p)));
  p.alpha = *m.gain_margin_lower * (1 - 1e-6);
  EXPECT_FALSE(is_stable(outer_poles(p)));
}

// Viscous friction in G_P: with β = b/J_m the plant ẋ = [0 1; 0 −β]x + [0; 1]a has the exact ZoH
//   Φ = [1, (1 − e^{−βT})/β; 0, e^{−βT}],   Γ = [(T − (1 − e^{−βT})/β)/β; (1 − e^{−βT})/β].
TEST(AnalysisLoopModel, ViscousFrictionIsTheExactZohOfTheDampedPlant) {
  const Scenario s = load_scenario(std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig6_regulation.yaml",
                                   {"plant.disturbance.friction.viscous=0.3", "sample_time=1e-3"});
  const LoopParams p = LoopParams::from(s);
  const double beta = 0.3 / s.plant.inertia, t = 1e-3, e = std::exp(-beta * t), w = (1.0 - e) / beta;
  EXPECT_DOUBLE_EQ(p.viscous_rate, beta);
  const PlantModel m = plant_model(p, true);
  EXPECT_NEAR(m.zoh.phi(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(m.zoh.phi(0, 1), w, 1e-15);
  EXPECT_NEAR(m.zoh.phi(1, 0), 0.0, 1e-15);
  EXPECT_NEAR(m.zoh.phi(1, 1), e, 1e-15);
  EXPECT_NEAR(m.zoh.gamma_new(0), (t - w) / beta, 1e-15);
  EXPECT_NEAR(m.zoh.gamma_new(1), w, 1e-15);
}
