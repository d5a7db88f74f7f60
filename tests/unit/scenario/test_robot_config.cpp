// robot: and axes: (core/scenario/robot_config.hpp) read strictly: each error names the file,
// line and key path with the range expected; --set reaches list items.
#include <gtest/gtest.h>

#include "core/scenario/config.hpp"
#include "core/scenario/session.hpp"

#include <cmath>

using namespace doblab;

namespace {

const std::string kArm = R"(name: arm
duration: 0.1
sample_time: 1.0e-3
robot:
  model: planar_2r
  links:
    - {length: 0.30, mass: 2.0, com: 0.15, inertia: 0.015}
    - {length: 0.25, mass: 1.0, com: 0.125, inertia: 0.005}
axes:
  - plant: {inertia: 0.003, torque_constant: 1.0, initial: {position: 0.2}}
    controller: {alpha: 1.0, nominal_torque_constant: 1.0, dob: {bandwidth: 300.0}, pd: {kp: 400.0, kd: 40.0}}
  - plant: {inertia: 0.002, torque_constant: 1.0, initial: {position: 1.0}}
    controller: {nominal_inertia: 0.04, nominal_torque_constant: 1.0, dob: {bandwidth: 300.0}, pd: {kp: 400.0, kd: 40.0}}
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    load_scenario_from_string(text, "r.yaml", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST(RobotConfig, TheArmReadsWithAlphaAtTheInitialConfiguration) {
  const Scenario s = load_scenario_from_string(kArm, "r.yaml");
  ASSERT_TRUE(s.robot);
  EXPECT_EQ(s.axes.size(), 2u);
  EXPECT_EQ(s.robot->arm.rotor[0], 0.003);
  EXPECT_EQ(s.robot->substeps, 8);
  // alpha = 1 at M_11(q2 = 1.0) = a1 + 2·a2·cos(1) + J_m,1: J_mn,1 = M_11(q0)
  const double a1 = 0.015 + 0.045 + 0.005 + 0.105625, a2 = 0.0375;
  EXPECT_NEAR(s.axes[0].controller.nominal_inertia, a1 + 2 * a2 * std::cos(1.0) + 0.003, 1e-15);
  EXPECT_EQ(s.plant.inertia, 0.003);  // s.plant is joint 0's
  const Scenario set = load_scenario_from_string(kArm, "r.yaml", {"axes[1].controller.dob.bandwidth=123"});
  EXPECT_EQ(set.axes[1].controller.dob_bandwidth, 123.0);
  EXPECT_EQ(set.axes[0].controller.dob_bandwidth, 300.0);
}

TEST(RobotConfig, BadInputNamesFileLineAndKey) {
  EXPECT_EQ(error_of(replaced(kArm, "com: 0.125", "com: 0.3")),
            "r.yaml:8: robot.links[1].com: expected a number in [0, 0.25] (from the joint, at most the link's length), got '0.3'");
  EXPECT_EQ(error_of(replaced(kArm, "{length: 0.30, mass: 2.0", "{length: 0.30, mass: 0.0")),
            "r.yaml:7: robot.links[0].mass: expected a number in (0, 1e+06], got '0.0'");
  EXPECT_EQ(error_of(replaced(kArm, "model: planar_2r", "model: independent")),
            "r.yaml:7: robot.links: expected no robot.links with model: independent, got a list (it belongs to planar_2r)");
  EXPECT_EQ(error_of(kArm + "plant: {inertia: 1.0, torque_constant: 1.0}\n"),
            "r.yaml:14: plant: expected no top-level plant: with robot:, got a mapping (each "
            "joint's is under axes[i])");
  EXPECT_EQ(error_of(replaced(kArm, "initial: {position: 1.0}}", "initial: {position: 1.0}, substeps: 16}")),
            "r.yaml:12: axes[1].plant.substeps: expected no plant.substeps on a planar_2r joint, got '16' (robot.substeps is "
            "the arm's)");
  EXPECT_NE(error_of(kArm, {"axes[2].plant.inertia=1"}).find("--set axes[2].plant.inertia=1: 'axes' has no item [2]"),
            std::string::npos);
  EXPECT_EQ(error_of(kArm + "faults:\n  - {kind: load_pulse, from: 0.01, to: 0.02, torque: 1.0, axis: 0}\n"),
            "r.yaml:15: faults[0].kind: expected payload_change, or with an axis delay, loss, sensor_freeze, sensor_bias, "
            "sensor_noise, got 'load_pulse' (the other kinds are one axis's so far (docs/design.md §12))");
  EXPECT_EQ(error_of(kArm + "faults:\n  - {kind: sensor_bias, from: 0.01, to: 0.02, position: 0.1}\n"),
            "r.yaml:15: faults[0].axis: required key is missing (expected the joint the fault is about, 0..1)");
  EXPECT_EQ(error_of(kArm + "faults:\n  - {kind: sensor_bias, from: 0.01, to: 0.02, position: 0.1, axis: 2}\n"),
            "r.yaml:15: faults[0].axis: expected a joint of the robot, 0..1, got '2'");
  EXPECT_EQ(error_of(kArm + "faults:\n  - {kind: payload_change, at: 0.05, mass: 0.5, axis: 1}\n"),
            "r.yaml:15: faults[0].axis: expected no axis: payload_change is the whole arm's, got '1'");
  const std::string single = "name: one\nduration: 0.1\nsample_time: 1.0e-3\nplant: {inertia: 0.003, torque_constant: 1.0}\n"
                             "controller: {alpha: 1.0, nominal_torque_constant: 1.0, dob: {bandwidth: 300.0}, pd: {kp: 1.0, kd: 1.0}}\n";
  EXPECT_EQ(error_of(single + "faults:\n  - {kind: payload_change, at: 0.05, mass: 1.0}\n"),
            "r.yaml:7: faults[0].kind: expected payload_change only with robot: {model: planar_2r}, got 'payload_change'");
  EXPECT_EQ(error_of(single + "faults:\n  - {kind: sensor_bias, from: 0.01, to: 0.02, position: 0.1, axis: 0}\n"),
            "r.yaml:7: faults[0].axis: expected no axis without robot: (a single axis), got '0'");
  EXPECT_EQ(error_of(single + "axes: []\n"), "r.yaml:6: axes: expected no axes without robot: (a single axis is plant: and "
                                             "controller:), got a list");
  EXPECT_EQ(error_of(kArm + "expect: {rms_error: {max: 1.0}}\n"),
            "r.yaml:14: expect.rms_error: expected only diverged, complete, classification and events in a robot's "
            "top-level expect:, got a mapping (a joint's figures, windows, stability and prediction go under "
            "axes[i].expect)");
}

TEST(RobotConfig, TheResolvedFormLoadsBackToTheSameScenario) {
  const Scenario s = load_scenario_from_string(kArm + "faults:\n  - {kind: payload_change, at: 0.05, mass: 0.5}\n", "r.yaml");
  const std::string text = runtime::canonical_text(s);
  EXPECT_NE(text.find("\"axes\""), std::string::npos);
  const Scenario back = load_scenario_from_string(text, "resolved.yaml");  // JSON is YAML
  EXPECT_EQ(runtime::canonical_text(back), text);
  EXPECT_EQ(back.axes[0].controller.nominal_inertia, s.axes[0].controller.nominal_inertia);
}
