// One analysis per distinct loop of a fault timeline, within a delay-weighted budget
// (core/analysis/loop_memo.hpp), and what predict_segments makes of it.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/analysis/loop_memo.hpp"
#include "core/analysis/segments.hpp"
#include "core/scenario/config.hpp"

using namespace doblab;
using namespace doblab::analysis;

namespace {

LoopParams loop_with_delay(double samples, double alpha = 1.0) {
  LoopParams p;
  p.delay_samples = samples;
  p.alpha = alpha;
  return p;
}

// Fig. 6 pure inertia (x = 0.1) with `faults` (a YAML flow sequence) and `sensor` (plant.sensor).
Scenario fig6_with(const std::string& faults, const std::string& sensor = "{}") {
  return load_scenario_from_string(
      "name: t\nduration: 1.0\nsample_time: 1.0e-4\n"
      "plant: {inertia: 0.003, torque_constant: 0.25, sensor: " + sensor + "}\n"
      "controller: {alpha: 1.0, nominal_torque_constant: 0.25, dob: {bandwidth: 1000.0}, pd: {kp: 1000.0, kd: 25.0}}\n"
      "faults: " + faults + "\n",
      "m.yaml");
}

}  // namespace

TEST(LoopMemo, CostIsCubicInTheDelayStates) {
  EXPECT_DOUBLE_EQ(loop_analysis_cost(loop_with_delay(0.0)), 1.0);
  EXPECT_DOUBLE_EQ(loop_analysis_cost(loop_with_delay(100.0)), 8.0);     // (1 + 1)³
  EXPECT_DOUBLE_EQ(loop_analysis_cost(loop_with_delay(1000.0)), 1331.0);  // (1 + 10)³
  EXPECT_DOUBLE_EQ(loop_analysis_cost(loop_with_delay(99.5)), 8.0);      // a fraction is one more state
  LoopParams p = loop_with_delay(50.0);
  p.position_delay = {8, 0.0};  // inside the structural core: 58 delay states
  EXPECT_DOUBLE_EQ(loop_analysis_cost(p), std::pow(1.58, 3));
  p.position_delay = {49, 0.5};  // beyond it: one dense problem of 2 + 5 + 50 + 50 = 107 states
  EXPECT_DOUBLE_EQ(loop_analysis_cost(p), std::pow(107 / 5.0, 3));
}

TEST(LoopMemo, AnalysesEachDistinctLoopOnceWithinTheBudget) {
  LoopMemo<double> memo(10.0);
  int calls = 0;
  const auto analyse = [&](const LoopParams& q) { ++calls; return q.alpha * 2.0; };
  for (int round = 0; round < 3; ++round) {
    for (int i = 1; i <= 10; ++i) EXPECT_EQ(memo.get(loop_with_delay(0.0, i), analyse), 2.0 * i);
  }
  EXPECT_EQ(calls, 10);  // ten distinct loops of one unit each: the whole budget, each once
  EXPECT_EQ(memo.distinct(), 10u);
  EXPECT_FALSE(memo.get(loop_with_delay(0.0, 11), analyse).has_value());  // an eleventh: refused
  EXPECT_EQ(memo.get(loop_with_delay(0.0, 3), analyse), 6.0);              // a known one: still served
  EXPECT_EQ(calls, 10);
  EXPECT_EQ(memo.refused(), 1u);

  LoopMemo<double> small(5.0);  // the first loop is analysed even beyond the budget
  EXPECT_EQ(small.get(loop_with_delay(100.0), analyse), 2.0);
  EXPECT_FALSE(small.get(loop_with_delay(0.0, 2), analyse).has_value());
}

TEST(LoopMemo, RepeatedWindowsShareOneAnalysisAndDistinctLongDelaysRunOutOfBudget) {
  // 40 identical command-delay windows of 20 samples: two distinct loops, every segment analysed.
  std::string same = "[";
  for (int i = 0; i < 40; ++i) {
    same += (i ? ", " : "") + std::string("{kind: delay, path: command, from: ") + std::to_string(0.02 * i) +
            ", to: " + std::to_string(0.02 * i + 0.01) + ", samples: 20}";
  }
  const auto a = predict_segments(fig6_with(same + "]"));
  ASSERT_EQ(a.size(), 80u);  // 40 windows, each followed by a delay-free stretch
  for (const auto& p : a) {
    ASSERT_TRUE(p.max_pole_modulus.has_value()) << p.from << " " << p.note;
    EXPECT_EQ(*p.max_pole_modulus, p.command_delay > 0 ? *a[0].max_pole_modulus : *a[1].max_pole_modulus);
  }
  EXPECT_NE(*a[0].max_pole_modulus, *a[1].max_pole_modulus);  // the delay changes the loop

  // Four inertia changes at 1000 samples of loop delay: (1 + 10)³ = 1331 units each, so the
  // 3000-unit budget takes the first two loops and refuses the rest, saying why.
  const auto b = predict_segments(fig6_with(
      "[{kind: delay, path: command, from: 0, to: 1.0, samples: 1000}, {kind: inertia_change, at: 0.2, inertia: 0.0033},"
      " {kind: inertia_change, at: 0.4, inertia: 0.0036}, {kind: inertia_change, at: 0.6, inertia: 0.0039}]"));
  ASSERT_EQ(b.size(), 4u);
  EXPECT_TRUE(b[0].max_pole_modulus && b[1].max_pole_modulus);
  for (int i : {2, 3}) {
    EXPECT_EQ(b[i].verdict, "outside the analysis range");
    EXPECT_EQ(b[i].note, kBudgetSpent);
    EXPECT_FALSE(b[i].max_pole_modulus.has_value());
  }
}

TEST(LoopMemo, ALoopOutsideTheRangeChargesNothingAndKeepsItsReason) {
  LoopMemo<double> memo(10.0);
  const auto refuse = [](const LoopParams&) -> double { throw std::invalid_argument("outside"); };
  EXPECT_THROW(memo.get(loop_with_delay(1000.0), refuse), std::invalid_argument);  // 1331 units: not charged
  for (int i = 1; i <= 10; ++i) EXPECT_TRUE(memo.get(loop_with_delay(0.0, i), [](const LoopParams& q) { return q.alpha; }));
  EXPECT_EQ(memo.refused(), 0u);

  // With 20 samples of position delay (beyond the structural core) a 1000-sample window is one
  // dense problem of 1027 states: it says why it is outside, the delay-free stretches are analysed.
  const auto segs = predict_segments(
      fig6_with("[{kind: delay, path: command, from: 0.3, to: 0.4, samples: 1000}, {kind: inertia_change, at: 0.6, inertia: 0.0036}]",
                "{position_delay: {samples: 20}}"));
  ASSERT_EQ(segs.size(), 4u);
  EXPECT_EQ(segs[1].verdict, "outside the analysis range");
  EXPECT_NE(segs[1].note.find("one dense eigenproblem of 1027 states per stability test"), std::string::npos) << segs[1].note;
  for (int i : {0, 2, 3}) EXPECT_TRUE(segs[i].max_pole_modulus.has_value()) << i << " " << segs[i].note;
}
