// Stable intervals: known boundaries, delays, and agreement with doblab::simulate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/analysis/analyzer.hpp"
#include "core/scenario/config.hpp"
#include "core/runtime/simulator.hpp"

using namespace doblab;
using namespace doblab::analysis;

namespace {

const std::vector<std::string> kNoDisturbance = {"plant.disturbance.friction.coulomb=0",
                                                 "plant.disturbance.friction.viscous=0",
                                                 "plant.disturbance.load_steps=[]"};

Scenario undisturbed_paper(const char* file, std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.end(), kNoDisturbance.begin(), kNoDisturbance.end());
  return load_scenario(std::string(DOBLAB_SOURCE_DIR) + "/config/paper/" + file, overrides);
}

// Simulated verdict: the step error's envelope shrinks (stable) or grows / diverges. The
// duration makes the slowest mode change by e^{±6} between the two windows compared.
bool simulation_converges(Scenario s, double alpha) {
  s.controller.nominal_inertia =
      alpha * s.plant.inertia * s.controller.nominal_torque_constant / s.plant.torque_constant;
  LoopParams p = LoopParams::from(s);
  const double rate = std::abs(std::log(max_modulus(outer_poles(p))));
  const int n = std::clamp(static_cast<int>(24.0 / std::max(rate, 1e-9)), 400, 300000);
  s.duration = n * s.sample_time;
  const SimulationResult r = simulate(s);
  if (r.diverged) return false;
  const auto envelope = [&](int from, int to) {
    double m = 0.0;
    for (int k = from; k < to; ++k) {
      const auto& rec = r.samples[static_cast<std::size_t>(k)];
      m = std::max(m, std::abs(rec.plant.q - rec.controller.q_ref));
    }
    return m;
  };
  return envelope(3 * n / 4, n) < envelope(n / 4, n / 2);
}

}  // namespace

TEST(AnalysisIntervals, Fig5DiscreteUpperEndIsFiniteContinuousIsNot) {
  const AnalysisResult r = analyze(undisturbed_paper("fig5.yaml"));
  ASSERT_EQ(r.alpha_intervals.size(), 1u);
  ASSERT_TRUE(r.alpha_intervals[0].hi.has_value());
  EXPECT_NEAR(*r.alpha_intervals[0].hi, 2.0 / (750 * 1e-3), 1e-9);  // x = 2
  ASSERT_EQ(r.continuous.alpha_intervals.size(), 1u);
  EXPECT_FALSE(r.continuous.alpha_intervals[0].hi.has_value());
  EXPECT_NEAR(r.continuous.alpha_intervals[0].lo, r.continuous.eq6_alpha_min, 1e-9 * r.continuous.eq6_alpha_min);
  // Discrete lower end is above the continuous one (sampling costs phase).
  EXPECT_GT(r.alpha_intervals[0].lo, r.continuous.eq6_alpha_min);
  ASSERT_EQ(r.g_intervals.size(), 1u);
  EXPECT_NEAR(*r.g_intervals[0].hi, 2.0 / 1e-3, 1e-9 * 2000);
  EXPECT_TRUE(r.continuous.g_intervals.size() == 1 && !r.continuous.g_intervals[0].hi);
}

TEST(AnalysisIntervals, LowerAlphaBoundRisesWithCommandDelay) {
  for (const char* file : {"fig5.yaml", "fig6_regulation.yaml"}) {
    double previous = 0.0;
    for (int d = 0; d <= 3; ++d) {
      const auto v = discrete_alpha_intervals(
          LoopParams::from(undisturbed_paper(file, {"network.command_delay.samples=" + std::to_string(d)})));
      ASSERT_FALSE(v.empty()) << file << " d=" << d;
      EXPECT_GT(v.front().lo, previous) << file << " d=" << d;
      previous = v.front().lo;
    }
  }
}

TEST(AnalysisIntervals, StateAndCommandDelaysAreTheSameLoop) {
  const auto a = discrete_alpha_intervals(LoopParams::from(undisturbed_paper("fig5.yaml", {"network.command_delay.samples=1"})));
  const auto b = discrete_alpha_intervals(LoopParams::from(undisturbed_paper("fig5.yaml", {"network.state_delay.samples=1"})));
  ASSERT_EQ(a.size(), b.size());
  EXPECT_DOUBLE_EQ(a[0].lo, b[0].lo);
}

TEST(AnalysisIntervals, PredictionAgreesWithSimulation) {
  const std::vector<std::vector<std::string>> delays = {
      {}, {"network.command_delay.samples=1"}, {"network.command_delay.fraction=0.5"}};
  for (const auto& delay : delays) {
    const Scenario s = undisturbed_paper("fig5.yaml", delay);
    const auto intervals = discrete_alpha_intervals(LoopParams::from(s));
    ASSERT_FALSE(intervals.empty());
    for (const auto& i : intervals) {
      std::vector<double> edges;
      if (i.lo > 0) edges.push_back(i.lo);
      if (i.hi) edges.push_back(*i.hi);
      for (double edge : edges) {
        const bool upper = i.hi && edge == *i.hi;
        const double inside = upper ? edge * 0.99 : edge * 1.01;
        const double outside = upper ? edge * 1.01 : edge * 0.99;
        const std::string what = (delay.empty() ? std::string("no delay") : delay[0]) + " edge " + std::to_string(edge);
        EXPECT_TRUE(simulation_converges(s, inside)) << what;
        EXPECT_FALSE(simulation_converges(s, outside)) << what;
      }
    }
  }
}

TEST(AnalysisIntervals, Fig6PredictionAgreesWithSimulation) {
  const Scenario s = undisturbed_paper("fig6_regulation.yaml");
  const auto intervals = discrete_alpha_intervals(LoopParams::from(s));
  ASSERT_EQ(intervals.size(), 1u);
  EXPECT_TRUE(simulation_converges(s, *intervals[0].hi * 0.99));
  EXPECT_FALSE(simulation_converges(s, *intervals[0].hi * 1.01));
  EXPECT_TRUE(simulation_converges(s, intervals[0].lo * 1.01));
  EXPECT_FALSE(simulation_converges(s, intervals[0].lo * 0.99));
}
