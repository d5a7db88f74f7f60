// The fault timeline cut into linear segments (core/analysis/segments.hpp): boundaries, the loop
// of each segment (J_m, K_τ, delays) and its prediction, with the numbers of docs/analysis.md.
#include <gtest/gtest.h>

#include <cmath>

#include "core/analysis/segments.hpp"
#include "core/scenario/config.hpp"
#include "core/rundir/metrics.hpp"
#include "core/rundir/run_output.hpp"

using namespace doblab;
using namespace doblab::analysis;

namespace {

// Fig. 6 pure inertia: T_s = 0.1 ms, g = 1000, K_P = 1000, K_D = 25, alpha = 1 (x = 0.1), 10000 samples.
Scenario fig6(const std::string& faults, const std::vector<std::string>& overrides = {}) {
  const std::string text =
      "name: t\nduration: 1.0\nsample_time: 1.0e-4\n"
      "plant: {inertia: 0.003, torque_constant: 0.25}\n"
      "controller: {alpha: 1.0, nominal_torque_constant: 0.25, dob: {bandwidth: 1000.0}, pd: {kp: 1000.0, kd: 25.0}}\n"
      "faults:\n" +
      faults;
  return load_scenario_from_string(text, "s.yaml", overrides);
}

// Fig. 5: T_s = 1 ms, g = 750, K_P = 1000, K_D = 250, alpha = 1 (x = 0.75), 1000 samples.
Scenario fig5(const std::string& faults) {
  const std::string text =
      "name: t\nduration: 1.0\nsample_time: 1.0e-3\n"
      "plant: {inertia: 0.003, torque_constant: 0.25}\n"
      "controller: {alpha: 1.0, nominal_torque_constant: 0.25, dob: {bandwidth: 750.0}, pd: {kp: 1000.0, kd: 250.0}}\n"
      "faults:\n" +
      faults;
  return load_scenario_from_string(text, "s.yaml");
}

}  // namespace

TEST(Segments, NoLinearFaultIsOneSegment) {
  const Scenario s = fig6("  - {kind: loss, path: both, from: 0.4, to: 0.5, rate: 1}\n  - {kind: controller_crash, at: 0.6}\n");
  EXPECT_FALSE(has_linear_faults(s.faults));
  const auto segs = timeline_segments(s);
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_EQ(segs[0].k_from, 0);
  EXPECT_EQ(segs[0].k_to, 10000);
  EXPECT_TRUE(segs[0].faults.empty());
  const auto p = predict_segments(s);
  ASSERT_EQ(p.size(), 1u);
  // the fault-free Fig. 6 loop (summary.json predicted.max_pole_modulus of fig6_regulation)
  EXPECT_NEAR(*p[0].max_pole_modulus, 0.9987481125, 1e-10);
  EXPECT_EQ(p[0].verdict, "stable");
}

TEST(Segments, InertiaDoublingHalvesAlphaAndX) {
  const Scenario s = fig6("  - {kind: inertia_change, at: 0.5, inertia: 0.006}\n");
  const auto p = predict_segments(s);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].k_from, 0);
  EXPECT_EQ(p[0].k_to, 5000);
  EXPECT_EQ(p[1].k_from, 5000);
  EXPECT_EQ(p[1].k_to, 10000);
  EXPECT_DOUBLE_EQ(p[1].from, 0.5);
  EXPECT_DOUBLE_EQ(p[1].to, 1.0);
  EXPECT_NEAR(p[0].alpha, 1.0, 1e-15);
  EXPECT_NEAR(p[0].x, 0.1, 1e-15);
  EXPECT_NEAR(p[1].alpha, 0.5, 1e-15);  // α = J_mn·K_τ/(J_m·K_τn) = 0.003/0.006
  EXPECT_NEAR(p[1].x, 0.05, 1e-15);
  EXPECT_DOUBLE_EQ(p[1].inertia, 0.006);
  EXPECT_TRUE(p[0].faults.empty());
  ASSERT_EQ(p[1].faults.size(), 1u);
  EXPECT_EQ(p[1].verdict, "stable");
  EXPECT_LT(*p[1].max_pole_modulus, 1.0);
  EXPECT_EQ(prediction_line(p).rfind("predicted stable in all 2 segments (max x = 0.1", 0), 0u) << prediction_line(p);
}

TEST(Segments, InertiaChangePastXTwoIsPredictedUnstableFromItsSample) {
  // J_m/22: α = 22, x = 2.2 > 2 (paper variant inner pole 1 − x = −1.2)
  const Scenario s = fig6("  - {kind: inertia_change, at: 0.8, inertia: 1.3636363636363637e-4}\n");
  const auto p = predict_segments(s);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].verdict, "stable");
  EXPECT_EQ(p[1].verdict, "unstable");
  EXPECT_EQ(p[1].k_from, 8000);
  EXPECT_NEAR(p[1].x, 2.2, 1e-12);
  EXPECT_GT(*p[1].max_pole_modulus, 1.2 - 1e-6);  // at least the inner pole |1 − x|
  EXPECT_EQ(prediction_line(p).rfind("predicted unstable from 0.80 s (x = 2.2, max|p| = ", 0), 0u) << prediction_line(p);
}

TEST(Segments, DelayWindowReplacesThePathDelay) {
  // base: 1 sample of state delay; window: 10 samples on the command path from 0.4 to 0.6 s
  const Scenario s = fig6("  - {kind: delay, path: command, from: 0.4, to: 0.6, samples: 10}\n",
                          {"network.state_delay.samples=1"});
  const auto p = predict_segments(s);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].k_to, 4000);
  EXPECT_EQ(p[1].k_from, 4000);
  EXPECT_EQ(p[1].k_to, 6000);
  EXPECT_EQ(p[2].k_from, 6000);
  EXPECT_DOUBLE_EQ(p[0].loop_delay(), 1.0);
  EXPECT_DOUBLE_EQ(p[1].state_delay, 1.0);
  EXPECT_DOUBLE_EQ(p[1].command_delay, 10.0);
  EXPECT_DOUBLE_EQ(p[1].loop_delay(), 11.0);
  EXPECT_DOUBLE_EQ(p[2].loop_delay(), 1.0);
  ASSERT_EQ(p[1].faults.size(), 1u);
  EXPECT_TRUE(p[2].faults.empty());
  // Fig. 6 at α = 1: 11 samples of loop delay is inside the delay margin (14.6 samples)
  EXPECT_EQ(p[1].verdict, "stable");
}

TEST(Segments, BothPathsReplacesBothDelays) {
  const Scenario s = fig6("  - {kind: delay, path: both, from: 0.2, to: 0.3, samples: 2, fraction: 0.5}\n");
  const auto p = predict_segments(s);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_DOUBLE_EQ(p[1].state_delay, 2.5);
  EXPECT_DOUBLE_EQ(p[1].command_delay, 2.5);
  EXPECT_DOUBLE_EQ(p[1].loop_delay(), 5.0);
}

TEST(Segments, QuarterSampleDelayRaisesTheFig6AlphaLimit) {
  // α = 25 (x = 2.5): unstable without delay, stable with 0.25 samples (docs/analysis.md: α limit 37.5)
  const Scenario s = fig6("  - {kind: delay, path: command, from: 0.0, to: 0.5, fraction: 0.25}\n", {"controller.alpha=25"});
  const auto p = predict_segments(s);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].verdict, "stable");
  EXPECT_NEAR(*p[0].max_pole_modulus, 0.9987306967, 1e-9);
  EXPECT_EQ(p[1].verdict, "unstable");
  EXPECT_NEAR(*p[1].max_pole_modulus, 1.511234707, 1e-8);
  EXPECT_EQ(prediction_line(p).rfind("predicted unstable from 0.50 s (x = 2.5, max|p| = 1.51123", 0), 0u)
      << prediction_line(p);
}

TEST(Segments, OneAndAHalfSamplesDestabiliseFig5AndAWindowToTheEnd) {
  const Scenario s = fig5("  - {kind: delay, path: command, from: 0.3, to: 1.0, samples: 1, fraction: 0.5}\n");
  const auto p = predict_segments(s);
  ASSERT_EQ(p.size(), 2u);  // 0.3–1.0 ends with the run: no third segment
  EXPECT_EQ(p[0].verdict, "stable");
  EXPECT_NEAR(*p[0].max_pole_modulus, 0.9959504688, 1e-9);
  EXPECT_EQ(p[1].verdict, "unstable");
  EXPECT_NEAR(*p[1].max_pole_modulus, 1.1651122825, 1e-9);
  EXPECT_NEAR(*p[1].growth_rate, std::log(1.1651122825), 1e-9);
}

TEST(Segments, UnstableWindowThatEndsIsASpan) {
  // 20 samples of command delay at α = 1 on Fig. 6 is beyond the delay margin (max|p| 1.011)
  const Scenario s = fig6("  - {kind: delay, path: command, from: 0.4, to: 0.6, samples: 20}\n");
  const auto p = predict_segments(s);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1].verdict, "unstable");
  EXPECT_NEAR(*p[1].max_pole_modulus, 1.0109482978, 1e-9);
  EXPECT_EQ(prediction_line(p).rfind("predicted unstable from 0.40 s to 0.60 s (x = 0.1", 0), 0u) << prediction_line(p);
}

TEST(Segments, InstantsApplyInOrderOfTimeAndTorqueConstantChangesAlpha) {
  // K_τ 0.25 -> 0.5 at 0.2 s: α doubles (α = J_mn·K_τ/(J_m·K_τn)); then J_m doubles at 0.6 s: back to 1
  const Scenario s = fig6(
      "  - {kind: inertia_change, at: 0.6, inertia: 0.006}\n"
      "  - {kind: torque_constant_change, at: 0.2, torque_constant: 0.5}\n");
  const auto p = predict_segments(s);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0].alpha, 1.0, 1e-15);
  EXPECT_NEAR(p[1].alpha, 2.0, 1e-15);
  EXPECT_NEAR(p[2].alpha, 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(p[2].torque_constant, 0.5);
  EXPECT_DOUBLE_EQ(p[2].inertia, 0.006);
  EXPECT_EQ(p[2].faults.size(), 2u);
}

TEST(Segments, SummaryJsonCarriesThemWithLinearFaultsOnly) {
  const Scenario s = fig6("  - {kind: inertia_change, at: 0.5, inertia: 0.006}\n");
  std::vector<TrajectoryRow> rows(3);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].k = static_cast<std::int64_t>(i);
  const nlohmann::json j = summary_json(summarize(s, rows, false, std::nullopt));
  ASSERT_EQ(j["predicted_segments"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["predicted_segments"][1]["x"].get<double>(), 0.05);
  EXPECT_EQ(j["predicted_segments"][1]["k_from"], 5000);
  EXPECT_EQ(j["predicted_segments"][1]["verdict"], "stable");
  EXPECT_EQ(j["predicted_segments"][1]["faults"], nlohmann::json::array({0}));
  const Scenario plain = fig6("  []\n");
  EXPECT_TRUE(summary_json(summarize(plain, rows, false, std::nullopt))["predicted_segments"].empty());
}
