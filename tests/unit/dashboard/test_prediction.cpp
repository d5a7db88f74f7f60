#include <gtest/gtest.h>

#include <cmath>

#include "core/analysis/analyzer.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/simulator.hpp"
#include "dashboard/prediction.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::dashboard;

TEST(DashboardPrediction, VerdictIsTheAnalysisDominantPole) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml");
  const auto j = predicted_verdict(s);
  const auto r = analysis::analyze(s);
  EXPECT_DOUBLE_EQ(j["max_pole_modulus"].get<double>(), r.outer.max_pole_modulus);
  EXPECT_TRUE(j["stable"].get<bool>());
  EXPECT_NEAR(j["x"].get<double>(), 0.1, 1e-12);
  // |p| = exp(−ζ·ω_n·T_s) for p = exp(s·T_s)
  const double zeta = j["dominant"]["zeta"], wn = j["dominant"]["wn"];
  EXPECT_NEAR(std::exp(-zeta * wn * s.sample_time), r.outer.max_pole_modulus, 1e-12);
  EXPECT_NEAR(j["ln_max_pole"].get<double>(), std::log(r.outer.max_pole_modulus), 1e-15);
}

TEST(DashboardPrediction, UnstableScenarioIsFlagged) {
  const Scenario s = test::paper_scenario("fig6_regulation_g22000.yaml");
  const auto j = predicted_verdict(s);
  EXPECT_FALSE(j["stable"].get<bool>());
  EXPECT_GT(j["max_pole_modulus"].get<double>(), 1.0);
  EXPECT_NE(j["verdict"].get<std::string>().find("unstable"), std::string::npos);
}

TEST(DashboardPrediction, SummaryBlockGivesTheSameVerdictAsTheScenario) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml", {"network.state_delay.samples=1",
                                                                   "network.command_delay.fraction=0.5"});
  const nlohmann::json summary{{"scenario", scenario_json(s)}};
  const auto back = scenario_from_summary(summary);
  ASSERT_TRUE(back);
  EXPECT_DOUBLE_EQ(predicted_verdict(*back)["max_pole_modulus"].get<double>(),
                   predicted_verdict(s)["max_pole_modulus"].get<double>());
  EXPECT_FALSE(scenario_from_summary(nlohmann::json{{"scenario", {{"kp", 1}}}}));
}

TEST(DashboardPrediction, ResponseIsTheSimulatorWithoutNonlinearElementsAndIsLinear) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml");
  // Without friction (the only nonlinear element of fig6) the linear response is simulate() itself.
  const Scenario smooth = test::paper_scenario("fig6_regulation.yaml", test::frictionless({"plant.disturbance.load_steps=[{time: 0.5, torque: 0.2}]"}));
  const auto sim = simulate(smooth);
  const auto resp = predicted_response(s, 100000);
  ASSERT_EQ(resp["q"].size(), sim.samples.size());
  for (std::size_t i = 0; i < sim.samples.size(); i += 997) {
    ASSERT_EQ(resp["q"][i].get<double>(), sim.samples[i].plant.q) << i;
  }
  // Linearity: twice the reference and twice the load give twice the response.
  const Scenario twice = test::paper_scenario(
      "fig6_regulation.yaml", {"controller.reference.amplitude=2.0", "plant.disturbance.load_steps=[{time: 0.5, torque: 0.4}]"});
  const auto resp2 = predicted_response(twice, 500);
  const auto resp1 = predicted_response(s, 500);
  ASSERT_EQ(resp1["q"].size(), 500u);
  for (std::size_t i = 0; i < 500; ++i) {
    ASSERT_NEAR(resp2["q"][i].get<double>(), 2.0 * resp1["q"][i].get<double>(), 1e-9) << i;
  }
  // A realtime scenario predicts the same discrete model (the timing mode is not part of it).
  const auto rt = predicted_response(test::paper_scenario("fig6_regulation.yaml", {"mode=realtime"}), 500);
  for (std::size_t i = 0; i < 500; ++i) ASSERT_EQ(rt["q"][i].get<double>(), resp1["q"][i].get<double>()) << i;
  // And the nonlinear run differs from it (friction is there).
  const auto full = simulate(s);
  EXPECT_GT(std::abs(full.samples.back().plant.q - resp1["q"].back().get<double>()), 1e-6);
}
