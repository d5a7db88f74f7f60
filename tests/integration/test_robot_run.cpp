// A robot over DDS (docs/design.md §12): a lockstep `doblab run` of the two-link arm and of six
// independent axes equals `doblab simulate` bit for bit — states, commands and records keyed by
// axis, one controller process per joint (the default) or one for all, with loop delays and the
// payload changes of the pick and place.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>

#include "tests/integration/run_support.hpp"

using namespace doblab::test;
using nlohmann::json;

namespace {

std::string scenario(const std::string& name) { return std::string(DOBLAB_SOURCE_DIR) + "/config/scenarios/" + name; }

std::size_t controller_logs(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    n += f.rfind("controller", 0) == 0 && f.size() > 4 && f.substr(f.size() - 4) == ".log";
  }
  return n;
}

// The run and simulate of one scenario: the same trajectory.csv bytes, a complete and
// deterministic record of every joint, `controllers` controller processes.
void expect_run_equals_simulate(const std::string& config, const std::string& sets, std::size_t axes,
                                std::size_t controllers) {
  TempDir sim, run;
  const TestDomain domain;
  const auto s = doblab_simulate(config, sim.str(), sets);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const auto r = doblab_run(config, run.str(), domain, sets);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_trajectory(sim.str() + "/trajectory.csv", run.str() + "/trajectory.csv");
  const json j = read_json(run.str() + "/summary.json");
  EXPECT_TRUE(j.value("deterministic", false)) << j.dump();
  EXPECT_TRUE(j.value("complete", false)) << j["missing"].dump();
  ASSERT_EQ(j["axes"].size(), axes);
  const json sj = read_json(sim.str() + "/summary.json");
  for (std::size_t i = 0; i < axes; ++i) {
    EXPECT_EQ(j["axes"][i]["axis"], i);
    EXPECT_EQ(j["axes"][i]["plant"]["axis"], i) << "the plant's end record of joint " << i;
    EXPECT_EQ(j["axes"][i]["controller"]["axis"], i) << "the controller's end record of joint " << i;
    EXPECT_EQ(j["axes"][i]["timing"]["rejected_samples"], 0) << i;
    EXPECT_EQ(j["axes"][i]["rms_error"], sj["axes"][i]["rms_error"]) << i;
  }
  EXPECT_EQ(j["observed"], json({{"classification", sj["observed"]["classification"]}, {"axis", sj["observed"]["axis"]}}));
  EXPECT_EQ(controller_logs(run.str()), controllers);
  expect_nothing_left(domain);
}

}  // namespace

TEST(RobotRun, TheArmWithAControllerPerJointEqualsSimulateWithDelaysAndPayloadChanges) {
  const std::string delays = "--set network.command_delay.fraction=0.37 --set network.state_delay.fraction=0.21";
  expect_run_equals_simulate(scenario("arm_pick_place.yaml"), delays, 2, 2);
}

// Faults of one joint (`axis: i`): a state loss window on joint 1 and a sensor bias on joint 0,
// with the payload changes of the pick and place; still byte for byte.
TEST(RobotRun, TheArmWithFaultsOfOneJointEachEqualsSimulate) {
  const std::string faults =
      "--set 'faults=[{kind: payload_change, at: 1.0, mass: 0.5}, {kind: payload_change, at: 2.5, mass: 0.0}, "
      "{kind: loss, from: 1.2, to: 1.5, path: state, rate: 0.3, axis: 1}, "
      "{kind: sensor_bias, from: 2.0, to: 2.2, position: 0.002, axis: 0}]'";
  expect_run_equals_simulate(scenario("arm_pick_place.yaml"), faults, 2, 2);
}

TEST(RobotRun, TheArmWithOneControllerForBothJointsEqualsSimulate) {
  expect_run_equals_simulate(scenario("arm_gravity_hold.yaml"), "--set robot.controller_processes=one", 2, 1);
}

TEST(RobotRun, SixIndependentAxesEachWithItsControllerEqualSimulate) {
  expect_run_equals_simulate(scenario("six_axis_independent.yaml"), "", 6, 6);
}

// What a robot's run does not do yet is refused before anything starts, naming it; so is a live
// page for a joint the robot does not have.
TEST(RobotRun, ProcessFaultsAreRefusedForARobot) {
  TempDir run;
  const TestDomain domain;
  for (const std::string extra : {"--kill controller@0.1", "--set mode=realtime --set network.state_delay.fraction=0.5"}) {
    const auto r = doblab_run(scenario("arm_gravity_hold.yaml"), run.str(), domain, extra);
    EXPECT_EQ(r.exit_code, 2) << extra << ": " << r.output;
    EXPECT_NE(r.output.find("docs/design.md §12"), std::string::npos) << extra << ": " << r.output;
  }
  const auto p = doblab_run(scenario("arm_gravity_hold.yaml"), run.str(), domain, "--dashboard 0 --dashboard-axis 2");
  EXPECT_EQ(p.exit_code, 2) << p.output;
  EXPECT_NE(p.output.find("--dashboard-axis: joint 2 is not in the robot (axes 0-1)"), std::string::npos) << p.output;
  const auto m = run_command(bin("doblab-monitor") + " --config " + scenario("arm_gravity_hold.yaml") + " --axes 1");
  EXPECT_EQ(m.exit_code, 2) << m.output;
  EXPECT_NE(m.output.find("--axes I: the one joint the live page shows (with --http)"), std::string::npos) << m.output;
  const auto c = run_command(bin("doblab-controller") + " --config " + scenario("arm_gravity_hold.yaml") + " --axes 0,1");
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_NE(c.output.find("per_axis wants one joint per controller process"), std::string::npos) << c.output;
  const auto d = run_command(bin("doblab-controller") + " --config " + scenario("arm_gravity_hold.yaml") +
                             " --set robot.controller_processes=one --axes 2");
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_NE(d.output.find("joint 2 is not in the robot (axes 0-1)"), std::string::npos) << d.output;
  expect_nothing_left(domain);
}

// Without a monitor (what the bench compares with the bare keyed ping-pong): no record, and
// summary.json holds every joint's plant and controller end records as they came over DDS.
TEST(RobotRun, WithoutAMonitorTheSummaryHasEveryJointsEndRecords) {
  TempDir run;
  const TestDomain domain;
  const auto r = doblab_run(scenario("arm_gravity_hold.yaml"), run.str(), domain, "--no-monitor");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(run.path / "trajectory.csv"));
  const json j = read_json(run.str() + "/summary.json");
  EXPECT_TRUE(j["complete"].get<bool>()) << j["missing"].dump();
  EXPECT_TRUE(j["deterministic"].get<bool>()) << j["nondeterministic_reason"];
  EXPECT_EQ(j["robot"], "planar_2r");
  ASSERT_EQ(j["axes"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const json& a = j["axes"][i];
    EXPECT_EQ(a["axis"], i);
    EXPECT_EQ(a["plant"]["samples"], 1000) << a.dump();
    EXPECT_EQ(a["controller"]["axis"], i) << a.dump();
    EXPECT_NE(r.output.find("(no monitor) axis " + std::to_string(i) + ": samples 1000"), std::string::npos) << r.output;
  }
  expect_nothing_left(domain);
}

// Realtime at 1 kHz: every joint's state leaves at the period's deadline and each joint's command
// has its own deadline; the arm holds its pose (a command applied to the wrong joint would swing
// it away) and the record of both joints is complete.
TEST(RobotRun, TheArmInRealtimeHoldsItsPoseWithARecordOfBothJoints) {
  TempDir run;
  const TestDomain domain;
  const auto r = doblab_run(scenario("arm_gravity_hold.yaml"), run.str(), domain, "--set mode=realtime");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json j = read_json(run.str() + "/summary.json");
  EXPECT_TRUE(j.value("complete", false)) << j["missing"].dump();
  EXPECT_FALSE(j.value("deterministic", true));
  ASSERT_EQ(j["axes"].size(), 2u);
  std::map<int, double> last_q;
  std::size_t rows = 0;
  std::istringstream in(read_text(run.str() + "/trajectory.csv"));
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line.rfind("k,t,axis,q_ref,q,", 0), 0u) << line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) f.push_back(c);
    last_q[std::stoi(f[2])] = std::stod(f[4]);
    ++rows;
  }
  EXPECT_EQ(rows, 2000u);
  EXPECT_NEAR(last_q[0], 0.0, 1e-3);  // the references of config/scenarios/arm_gravity_hold.yaml
  EXPECT_NEAR(last_q[1], 0.5, 1e-3);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(j["axes"][i]["plant"]["axis"], i);
    EXPECT_EQ(j["axes"][i]["plant"]["rejected_commands"], 0) << i;
  }
  expect_nothing_left(domain);
}
