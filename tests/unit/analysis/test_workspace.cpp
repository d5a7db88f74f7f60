// Each joint of a robot analysed over its workspace (core/analysis/workspace.hpp): the range of
// M_ii from the §12 terms computed here by hand, each end equal to the single-axis analysis of a
// scenario written with J_m = M_ii, the payload phases' union, and the workspace verdict.
#include <gtest/gtest.h>

#include <cmath>

#include "core/analysis/workspace.hpp"

#include <nlohmann/json.hpp>
#include "core/scenario/config.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

namespace {

std::string scenario(const std::string& name) { return std::string(DOBLAB_SOURCE_DIR) + "/config/scenarios/" + name; }

// The single axis of joint 0 of arm_gravity_hold.yaml with J_m = `inertia`.
Scenario single_axis(double inertia) {
  const std::string text = "name: one\nduration: 1.0\nsample_time: 1.0e-3\nplant: {inertia: " + std::to_string(inertia) +
                           ", torque_constant: 1.0}\ncontroller: {nominal_inertia: 0.2, nominal_torque_constant: 1.0, "
                           "dob: {bandwidth: 300.0}, pd: {kp: 400.0, kd: 40.0}}\n";
  Scenario s = load_scenario_from_string(text, "one.yaml");
  s.plant.inertia = inertia;  // exactly (the text has 6 decimals)
  return s;
}

}  // namespace

TEST(Workspace, EachEndIsTheSingleAxisAnalysisAtThatInertia) {
  const Scenario s = load_scenario(scenario("arm_gravity_hold.yaml"));
  // a1 = I1 + m1·lc1² + I2 + m2·(l1² + lc2²) + m_p·(l1² + l2²), a2 = m2·l1·lc2 + m_p·l1·l2
  const double a1 = 0.015 + 2.0 * 0.15 * 0.15 + 0.005 + 1.0 * (0.09 + 0.125 * 0.125) + 0.2 * (0.09 + 0.0625);
  const double a2 = 1.0 * 0.3 * 0.125 + 0.2 * 0.3 * 0.25;
  const double lo = a1 - 2 * a2 + 0.003, hi = a1 + 2 * a2 + 0.003;
  const auto joints = analysis::analyze_joints(s);
  ASSERT_EQ(joints.size(), 2u);
  const auto& j = joints[0];
  EXPECT_NEAR(j.range.inertia_min, lo, 1e-15);
  EXPECT_NEAR(j.range.inertia_max, hi, 1e-15);
  EXPECT_NEAR(j.range.inertia_initial, a1 + 2 * a2 * std::cos(0.5) + 0.003, 1e-15);  // q2(0) = 0.5
  EXPECT_NEAR(j.range.alpha_max, 0.2 / lo, 1e-12);
  EXPECT_NEAR(j.range.alpha_min, 0.2 / hi, 1e-12);
  for (const auto& [at, inertia] : {std::pair{&j.at_min, lo}, std::pair{&j.at_max, hi}}) {
    const analysis::AnalysisResult one = analysis::analyze(single_axis(inertia));
    EXPECT_NEAR(at->alpha, one.alpha, 1e-12 * one.alpha);
    EXPECT_NEAR(at->outer.max_pole_modulus, one.outer.max_pole_modulus, 1e-12);
    EXPECT_NEAR(at->inner.x_max, one.inner.x_max, 1e-12);
    ASSERT_EQ(at->alpha_intervals.size(), one.alpha_intervals.size());
    EXPECT_NEAR(at->alpha_intervals[0].lo, one.alpha_intervals[0].lo, 1e-9 * one.alpha_intervals[0].lo);
  }
  // M_22 = a3 + J_m,2 everywhere
  const double a3 = 0.005 + 1.0 * 0.125 * 0.125 + 0.2 * 0.0625;
  EXPECT_NEAR(joints[1].range.inertia_min, a3 + 0.002, 1e-15);
  EXPECT_EQ(joints[1].range.inertia_min, joints[1].range.inertia_max);
  EXPECT_TRUE(j.stable_over_workspace);
}

TEST(Workspace, PayloadPhasesAndTheirUnion) {
  const Scenario s = load_scenario(scenario("arm_pick_place.yaml"));
  const analysis::JointRange r = analysis::joint_range(s, 0);
  ASSERT_EQ(r.phases.size(), 3u);  // 0 kg, 0.5 kg from 1.0 s, 0 kg from 2.5 s
  EXPECT_EQ(r.phases[1].payload, 0.5);
  EXPECT_DOUBLE_EQ(r.phases[1].from, 1.0);
  // with 0.5 kg: a2 grows by 0.5·0.3·0.25, a1 by 0.5·(0.09 + 0.0625)
  const double a1 = 0.015 + 0.045 + 0.005 + 0.105625, a2 = 0.0375;
  EXPECT_NEAR(r.phases[0].inertia_max, a1 + 2 * a2 + 0.003, 1e-15);
  EXPECT_NEAR(r.phases[1].inertia_max, a1 + 0.5 * 0.1525 + 2 * (a2 + 0.0375) + 0.003, 1e-15);
  EXPECT_EQ(r.inertia_max, r.phases[1].inertia_max);
  EXPECT_EQ(r.inertia_min, r.phases[0].inertia_min);  // the union
}

TEST(Workspace, AJointStableFoldedAndUnstableStretchedOutIsNotStableOverTheWorkspace) {
  const Scenario s = load_scenario(scenario("arm_workspace_alpha.yaml"));
  const auto joints = analysis::analyze_joints(s);
  const auto& j = joints[0];
  EXPECT_TRUE(j.at_min.outer.stable);   // folded: M_11 smallest, alpha largest
  EXPECT_FALSE(j.at_max.outer.stable);  // stretched out
  ASSERT_TRUE(j.interval);
  EXPECT_GT(j.interval->lo, j.range.alpha_min);
  EXPECT_LT(j.interval->lo, j.range.alpha_max);
  EXPECT_FALSE(j.stable_over_workspace);
  EXPECT_TRUE(joints[1].stable_over_workspace);
}

// `doblab design CONFIG --joint I` designs over the joint's workspace range (the real binary).
TEST(Workspace, DesignTakesTheJointsRange) {
  const auto r = test::run_command(test::doblab_bin() + " design " + scenario("arm_workspace_alpha.yaml") + " --joint 0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  const auto range = analysis::joint_range(load_scenario(scenario("arm_workspace_alpha.yaml")), 0);
  EXPECT_EQ(j["inertia_range"][0].get<double>(), range.inertia_min);
  EXPECT_EQ(j["inertia_range"][1].get<double>(), range.inertia_max);
  const auto none = test::run_command(test::doblab_bin() + " design " + scenario("arm_workspace_alpha.yaml"));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.output.find("--joint I"), std::string::npos) << none.output;
}
