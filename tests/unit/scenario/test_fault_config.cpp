// `faults:` validation (docs/design.md §8, core/scenario/fault_config.cpp): every fault kind read into the
// right Fault fields (k = round(t/T_s)), and every bad entry rejected with its exact message.
#include <gtest/gtest.h>

#include <string>

#include "core/scenario/config.hpp"
#include "tests/unit/test_config_error.hpp"

using namespace doblab;

namespace {

// 1000 samples of 1 ms; `faults:` starts at line 6, its first entry is line 7.
const std::string kFaultBase =
    "name: t\n"
    "duration: 1.0\n"
    "sample_time: 1.0e-3\n"
    "plant: {inertia: 0.003, torque_constant: 0.25}\n"
    "controller: {alpha: 1.0, nominal_torque_constant: 0.25, dob: {bandwidth: 750.0}, pd: {kp: 1000.0, kd: 250.0}}\n";

std::string with_faults(const std::string& entries) { return kFaultBase + "faults:\n" + entries; }

Scenario load(const std::string& entries, const std::vector<std::string>& overrides = {}) {
  return load_scenario_from_string(with_faults(entries), "f.yaml", overrides);
}

std::string fault_error_of(const std::string& entries, const std::vector<std::string>& overrides = {}) {
  return test::config_error_of([&] { load(entries, overrides); }, entries);
}

std::string error_of_text(const std::string& text) {
  return test::config_error_of([&] { load_scenario_from_string(text, "f.yaml"); }, text);
}

const Fault& only(const Scenario& s) {
  EXPECT_EQ(s.faults.faults.size(), 1u);
  return s.faults.faults.at(0);
}

}  // namespace

// ---- good entries, one per kind ----

TEST(FaultConfig, DelayWindowWithRoundingToSamples) {
  // 0.4004 s -> k 400 (400.4 rounds down), 0.6006 s -> k 601 (600.6 rounds up)
  const Scenario s = load("  - {kind: delay, path: command, from: 0.4004, to: 0.6006, samples: 1, fraction: 0.5}\n");
  const Fault& f = only(s);
  EXPECT_EQ(f.kind, FaultKind::delay);
  EXPECT_EQ(f.index, 0u);
  EXPECT_DOUBLE_EQ(f.from, 0.4004);
  EXPECT_DOUBLE_EQ(f.to, 0.6006);
  EXPECT_EQ(f.k_from, 400);
  EXPECT_EQ(f.k_to, 601);
  EXPECT_EQ(f.path, FaultPath::command);
  EXPECT_EQ(f.delay.samples, 1);
  EXPECT_DOUBLE_EQ(f.delay.fraction, 0.5);
  EXPECT_FALSE(f.delay.jitter.has_value());
  EXPECT_TRUE(f.active_at(400));
  EXPECT_TRUE(f.active_at(600));
  EXPECT_FALSE(f.active_at(601));
  EXPECT_FALSE(f.active_at(399));
  EXPECT_TRUE(f.on_path(FaultPath::command));
  EXPECT_FALSE(f.on_path(FaultPath::state));
}

TEST(FaultConfig, DelayDefaultsAndJitter) {
  const Scenario s = load("  - {kind: delay, path: both, from: 0.1, to: 0.2, jitter: {distribution: normal, scale: 0.5}}\n");
  const Fault& f = only(s);
  EXPECT_EQ(f.path, FaultPath::both);
  EXPECT_EQ(f.delay.samples, 0);
  EXPECT_DOUBLE_EQ(f.delay.fraction, 0.0);
  ASSERT_TRUE(f.delay.jitter.has_value());
  EXPECT_EQ(f.delay.jitter->distribution, JitterDistribution::normal);
  EXPECT_DOUBLE_EQ(f.delay.jitter->scale, 0.5);
  EXPECT_TRUE(f.on_path(FaultPath::state));
  EXPECT_TRUE(f.on_path(FaultPath::command));
  // jitter distribution defaults to uniform
  EXPECT_EQ(only(load("  - {kind: delay, path: state, from: 0.1, to: 0.2, jitter: {scale: 2}}\n")).delay.jitter->distribution,
            JitterDistribution::uniform);
}

TEST(FaultConfig, LossPartition) {
  const Scenario s = load("  - {kind: loss, path: state, from: 0.40, to: 0.45, rate: 1.0}\n");
  const Fault& f = only(s);
  EXPECT_EQ(f.kind, FaultKind::loss);
  EXPECT_EQ(f.path, FaultPath::state);
  EXPECT_DOUBLE_EQ(f.rate, 1.0);
  EXPECT_EQ(f.k_from, 400);
  EXPECT_EQ(f.k_to, 450);
}

TEST(FaultConfig, SensorFaults) {
  const Scenario s = load(
      "  - {kind: sensor_freeze, from: 0.70, to: 0.72}\n"
      "  - {kind: sensor_bias, from: 0.70, to: 0.80, position: 0.01}\n"
      "  - {kind: sensor_noise, from: 0.70, to: 0.80, velocity_std: 0.5}\n");
  ASSERT_EQ(s.faults.faults.size(), 3u);
  const Fault& freeze = s.faults.faults[0];
  EXPECT_EQ(freeze.kind, FaultKind::sensor_freeze);
  EXPECT_EQ(freeze.k_from, 700);
  EXPECT_EQ(freeze.k_to, 720);
  const Fault& bias = s.faults.faults[1];
  EXPECT_EQ(bias.kind, FaultKind::sensor_bias);
  EXPECT_EQ(bias.index, 1u);
  EXPECT_DOUBLE_EQ(bias.position, 0.01);
  EXPECT_DOUBLE_EQ(bias.velocity, 0.0);
  const Fault& noise = s.faults.faults[2];
  EXPECT_EQ(noise.kind, FaultKind::sensor_noise);
  EXPECT_DOUBLE_EQ(noise.position_std, 0.0);
  EXPECT_DOUBLE_EQ(noise.velocity_std, 0.5);
  EXPECT_EQ(noise.k_to, 800);
}

TEST(FaultConfig, LoadPulse) {
  const Scenario s = load("  - {kind: load_pulse, from: 0.60, to: 0.65, torque: -0.3}\n");
  const Fault& f = only(s);
  EXPECT_EQ(f.kind, FaultKind::load_pulse);
  EXPECT_DOUBLE_EQ(f.torque, -0.3);
  EXPECT_EQ(f.k_from, 600);
  EXPECT_EQ(f.k_to, 650);
}

TEST(FaultConfig, PlantParameterChangesAreInstants) {
  const Scenario s = load(
      "  - {kind: inertia_change, at: 0.8, inertia: 0.006}\n"
      "  - {kind: torque_constant_change, at: 0.2, torque_constant: 0.3}\n"
      "  - {kind: current_limit_change, at: 0.5, current_limit: 5}\n"
      "  - {kind: current_limit_change, at: 0.7, current_limit: null}\n");
  ASSERT_EQ(s.faults.faults.size(), 4u);
  const Fault& j = s.faults.faults[0];
  EXPECT_EQ(j.kind, FaultKind::inertia_change);
  EXPECT_EQ(j.k_from, 800);
  EXPECT_EQ(j.k_to, 800);
  EXPECT_DOUBLE_EQ(j.from, 0.8);
  EXPECT_DOUBLE_EQ(j.to, 0.8);
  EXPECT_DOUBLE_EQ(*j.value, 0.006);
  EXPECT_FALSE(j.active_at(800));  // an instant is no window
  const Fault& kt = s.faults.faults[1];
  EXPECT_EQ(kt.kind, FaultKind::torque_constant_change);
  EXPECT_EQ(kt.k_from, 200);
  EXPECT_DOUBLE_EQ(*kt.value, 0.3);
  EXPECT_DOUBLE_EQ(*s.faults.faults[2].value, 5.0);
  EXPECT_FALSE(s.faults.faults[3].value.has_value());  // null = no limit from 0.7 s on
}

TEST(FaultConfig, ControllerProcessFaults) {
  const Scenario s = load(
      "  - {kind: controller_freeze, from: 0.20, to: 0.25}\n"
      "  - {kind: controller_crash, at: 0.30}\n"
      "  - {kind: controller_restart, at: 0.50, memory: warm}\n"
      "  - {kind: controller_crash, at: 0.60}\n"
      "  - {kind: controller_restart, at: 0.70}\n");
  ASSERT_EQ(s.faults.faults.size(), 5u);
  EXPECT_EQ(s.faults.faults[0].kind, FaultKind::controller_freeze);
  EXPECT_EQ(s.faults.faults[0].k_from, 200);
  EXPECT_EQ(s.faults.faults[0].k_to, 250);
  EXPECT_EQ(s.faults.faults[1].k_from, 300);
  EXPECT_EQ(s.faults.faults[2].memory, RestartMemory::warm);
  EXPECT_EQ(s.faults.faults[4].memory, RestartMemory::cold);  // the default
  EXPECT_TRUE(s.faults.has_process_faults());
  EXPECT_TRUE(s.faults.has_warm_restart());
  EXPECT_TRUE(s.faults.controller_up(199));
  EXPECT_FALSE(s.faults.controller_up(200));  // frozen
  EXPECT_TRUE(s.faults.controller_up(250));
  EXPECT_FALSE(s.faults.controller_up(300));  // crashed
  EXPECT_FALSE(s.faults.controller_up(499));
  EXPECT_TRUE(s.faults.controller_up(500));   // restarted
  EXPECT_FALSE(s.faults.controller_up(650));
  EXPECT_TRUE(s.faults.controller_up(700));
}

TEST(FaultConfig, ControllerDownIntervalsAgreeWithControllerUp) {
  using Intervals = std::vector<std::pair<std::int64_t, std::int64_t>>;
  const Scenario s = load(
      "  - {kind: controller_freeze, from: 0.20, to: 0.25}\n"
      "  - {kind: controller_crash, at: 0.30}\n"
      "  - {kind: controller_restart, at: 0.50, memory: warm}\n"
      "  - {kind: load_pulse, from: 0.55, to: 0.58, torque: 0.1}\n"  // not a controller fault
      "  - {kind: controller_crash, at: 0.60}\n"
      "  - {kind: controller_freeze, from: 0.10, to: 0.12}\n");  // out of time order in the file
  EXPECT_EQ(s.faults.controller_down(1000), (Intervals{{100, 120}, {200, 250}, {300, 500}, {600, 1000}}));
  EXPECT_EQ(s.faults.controller_down(650), (Intervals{{100, 120}, {200, 250}, {300, 500}, {600, 650}}));
  EXPECT_EQ(s.faults.controller_down(250), (Intervals{{100, 120}, {200, 250}}));
  for (std::int64_t k = 0; k < 1000; ++k) {
    bool down = false;
    for (const auto& [a, b] : s.faults.controller_down(1000)) down = down || (a <= k && k < b);
    ASSERT_EQ(s.faults.controller_up(k), !down) << "k = " << k;
  }
  // touching intervals merge (a timeline the config would reject: a crash where a freeze ends)
  FaultTimeline t;
  t.faults.resize(2);
  t.faults[0].kind = FaultKind::controller_freeze;
  t.faults[0].k_from = 200;
  t.faults[0].k_to = 300;
  t.faults[1].kind = FaultKind::controller_crash;
  t.faults[1].k_from = t.faults[1].k_to = 300;
  EXPECT_EQ(t.controller_down(1000), (Intervals{{200, 1000}}));
  // no controller fault: none
  EXPECT_TRUE(load("  - {kind: monitor_crash, at: 0.3}\n").faults.controller_down(1000).empty());
}

TEST(FaultConfig, MonitorProcessFaultsAndStandbyCrash) {
  const Scenario s = load(
      "  - {kind: monitor_crash, at: 0.9}\n"
      "  - {kind: monitor_restart, at: 0.95}\n"
      "  - {kind: controller_crash, at: 0.3}\n",
      {"controller.standby=true"});
  ASSERT_EQ(s.faults.faults.size(), 3u);
  EXPECT_EQ(s.faults.faults[0].kind, FaultKind::monitor_crash);
  EXPECT_EQ(s.faults.faults[1].kind, FaultKind::monitor_restart);
  EXPECT_EQ(s.faults.faults[1].k_from, 950);
  EXPECT_TRUE(s.controller.standby);
  EXPECT_TRUE(s.faults.monitor_up(899));
  EXPECT_FALSE(s.faults.monitor_up(900));
  EXPECT_TRUE(s.faults.monitor_up(950));
}

TEST(FaultConfig, NoFaultsAndNull) {
  EXPECT_TRUE(load_scenario_from_string(kFaultBase, "f.yaml").faults.empty());
  EXPECT_TRUE(load_scenario_from_string(kFaultBase + "faults: null\n", "f.yaml").faults.empty());
  EXPECT_TRUE(load_scenario_from_string(kFaultBase + "faults: []\n", "f.yaml").faults.empty());
}

TEST(FaultConfig, WindowsOfOneKindOnOtherPathsOrTouchingMayCoexist) {
  const Scenario s = load(
      "  - {kind: delay, path: state, from: 0.1, to: 0.3, samples: 2}\n"
      "  - {kind: delay, path: command, from: 0.2, to: 0.4, samples: 3}\n"
      "  - {kind: loss, path: both, from: 0.1, to: 0.2, rate: 0.5}\n"
      "  - {kind: loss, path: both, from: 0.2, to: 0.3, rate: 1}\n");
  EXPECT_EQ(s.faults.faults.size(), 4u);
}

// ---- bad entries: the exact message ----

struct BadFault {
  const char* entries;
  const char* message;
};

class FaultConfigBad : public ::testing::TestWithParam<BadFault> {};

TEST_P(FaultConfigBad, ExactMessage) { EXPECT_EQ(fault_error_of(GetParam().entries), GetParam().message); }

INSTANTIATE_TEST_SUITE_P(
    EveryKind, FaultConfigBad,
    ::testing::Values(
        BadFault{"  - {from: 0.1, to: 0.2}\n",
                 "f.yaml:7: faults[0].kind: required key is missing (expected one of delay | loss | sensor_freeze | "
                 "sensor_bias | sensor_noise | load_pulse | inertia_change | torque_constant_change | "
                 "current_limit_change | controller_freeze | controller_crash | controller_restart | monitor_crash | "
                 "monitor_restart | payload_change)"},
        BadFault{"  - {kind: dealy, from: 0.1, to: 0.2}\n",
                 "f.yaml:7: faults[0].kind: expected one of delay | loss | sensor_freeze | sensor_bias | sensor_noise | "
                 "load_pulse | inertia_change | torque_constant_change | current_limit_change | controller_freeze | "
                 "controller_crash | controller_restart | monitor_crash | monitor_restart | payload_change, got 'dealy'"},
        BadFault{"  - 3\n", "f.yaml:7: faults[0]: expected a mapping {kind, ...}, got '3'"},
        // delay
        BadFault{"  - {kind: delay, from: 0.1, to: 0.2, samples: 1}\n",
                 "f.yaml:7: faults[0].path: required key is missing (expected one of state | command | both)"},
        BadFault{"  - {kind: delay, path: up, from: 0.1, to: 0.2}\n",
                 "f.yaml:7: faults[0].path: expected one of state | command | both, got 'up'"},
        BadFault{"  - {kind: delay, path: state, from: 0.1, to: 0.2, fraction: 1.0}\n",
                 "f.yaml:7: faults[0].fraction: expected a number in [0, 1), got '1.0'"},
        BadFault{"  - {kind: delay, path: state, from: 0.1, to: 0.2, samples: 1001}\n",
                 "f.yaml:7: faults[0].samples: expected an integer in [0, 1000], got '1001'"},
        BadFault{"  - {kind: delay, path: state, from: 0.1, to: 0.2, jitter: {scale: 1, shape: 2}}\n",
                 "f.yaml:7: faults[0].jitter.shape: unknown key (expected one of: distribution, scale)"},
        BadFault{"  - {kind: delay, path: state, from: 0.2, to: 0.2}\n",
                 "f.yaml:7: faults[0].to: expected a time at least one sample_time after from (0.2 s), got '0.2' "
                 "(faults act on whole samples, k = round(t/T_s))"},
        BadFault{"  - {kind: delay, path: state, from: 0.2, to: 0.2004}\n",
                 "f.yaml:7: faults[0].to: expected a time at least one sample_time after from (0.2 s), got '0.2004' "
                 "(faults act on whole samples, k = round(t/T_s))"},
        BadFault{"  - {kind: delay, path: state, from: 1.0, to: 1.2}\n",
                 "f.yaml:7: faults[0].from: expected a time before the end of the run, got '1.0' (the run has 1000 "
                 "samples (duration 1 s))"},
        BadFault{"  - {kind: delay, path: state, to: 0.2}\n",
                 "f.yaml:7: faults[0].from: required key is missing (expected a number in [0, 1e+06])"},
        BadFault{"  - {kind: delay, path: state, at: 0.2}\n",
                 "f.yaml:7: faults[0].from: required key is missing (expected a number in [0, 1e+06])"},
        BadFault{"  - {kind: delay, path: state, from: -0.1, to: 0.2}\n",
                 "f.yaml:7: faults[0].from: expected a number in [0, 1e+06], got '-0.1'"},
        BadFault{"  - {kind: delay, path: state, from: 0.1, to: 0.3}\n  - {kind: delay, path: both, from: 0.2, to: 0.4}\n",
                 "f.yaml:8: faults[1].from: expected a window that does not overlap faults[0] (delay 0.1–0.3 s), "
                 "got '0.2'"},
        // loss
        BadFault{"  - {kind: loss, path: state, from: 0.1, to: 0.2}\n",
                 "f.yaml:7: faults[0].rate: required key is missing (expected a number in (0, 1] (1 = partition))"},
        BadFault{"  - {kind: loss, path: state, from: 0.1, to: 0.2, rate: 0}\n",
                 "f.yaml:7: faults[0].rate: expected a number in (0, 1] (1 = partition), got '0'"},
        BadFault{"  - {kind: loss, path: command, from: 0.1, to: 0.3, rate: 1}\n  - {kind: loss, path: command, from: 0.25, to: 0.4, rate: 1}\n",
                 "f.yaml:8: faults[1].from: expected a window that does not overlap faults[0] (loss 0.1–0.3 s), "
                 "got '0.25'"},
        // sensor
        BadFault{"  - {kind: sensor_freeze, from: 0.1, to: 0.2, position: 0.1}\n",
                 "f.yaml:7: faults[0].position: unknown key (expected one of: axis, from, kind, to)"},
        BadFault{"  - {kind: sensor_bias, from: 0.1, to: 0.2}\n",
                 "f.yaml:7: faults[0].position: required key is missing (expected a non-zero position or velocity "
                 "bias)"},
        BadFault{"  - {kind: sensor_bias, from: 0.1, to: 0.2, position: 0, velocity: 0.0}\n",
                 "f.yaml:7: faults[0].position: expected a non-zero position or velocity bias, got '0'"},
        BadFault{"  - {kind: sensor_bias, from: 0.1, to: 0.2, positon: 0.1}\n",
                 "f.yaml:7: faults[0].positon: unknown key, did you mean 'position'? (faults[0].position is required: "
                 "a non-zero position or velocity bias)"},
        BadFault{"  - {kind: sensor_noise, from: 0.1, to: 0.2, velocity_std: -1}\n",
                 "f.yaml:7: faults[0].velocity_std: expected a number in [0, 1e+09], got '-1'"},
        BadFault{"  - {kind: sensor_noise, from: 0.1, to: 0.2}\n",
                 "f.yaml:7: faults[0].velocity_std: required key is missing (expected a position_std or velocity_std "
                 "> 0)"},
        BadFault{"  - {kind: sensor_noise, from: 0.1, to: 0.2, velocity_std: 0}\n",
                 "f.yaml:7: faults[0].velocity_std: expected a position_std or velocity_std > 0, got '0'"},
        BadFault{"  - {kind: sensor_noise, from: 0.1, to: 0.2, velocty_std: 0.5}\n",
                 "f.yaml:7: faults[0].velocty_std: unknown key, did you mean 'velocity_std'? (faults[0].velocity_std is "
                 "required: a position_std or velocity_std > 0)"},
        // load
        BadFault{"  - {kind: load_pulse, from: 0.1, to: 0.2}\n",
                 "f.yaml:7: faults[0].torque: required key is missing (expected a number in [-1e+09, 1e+09])"},
        BadFault{"  - {kind: load_pulse, from: 0.1, to: 0.2, torque: '0.3'}\n",
                 "f.yaml:7: faults[0].torque: expected a number in [-1e+09, 1e+09], got the quoted string '0.3' (a "
                 "number must be written plain, without quotes or tags)"},
        // plant parameters
        BadFault{"  - {kind: inertia_change, at: 0.5, inertia: 0}\n",
                 "f.yaml:7: faults[0].inertia: expected a number in [1e-09, 1e+06], got '0'"},
        BadFault{"  - {kind: inertia_change, from: 0.5, inertia: 0.006}\n",
                 "f.yaml:7: faults[0].at: required key is missing (expected a number in [0, 1e+06])"},
        BadFault{"  - {kind: inertia_change, at: 0.5, to: 0.6, inertia: 0.006}\n",
                 "f.yaml:7: faults[0].to: unknown key (expected one of: at, axis, inertia, kind)"},
        BadFault{"  - {kind: inertia_change, at: 1.5, inertia: 0.006}\n",
                 "f.yaml:7: faults[0].at: expected a time before the end of the run, got '1.5' (the run has 1000 "
                 "samples (duration 1 s))"},
        BadFault{"  - {kind: torque_constant_change, at: 0.5, torque_constant: -0.25}\n",
                 "f.yaml:7: faults[0].torque_constant: expected a number in [1e-09, 1e+06], got '-0.25'"},
        BadFault{"  - {kind: current_limit_change, at: 0.5}\n",
                 "f.yaml:7: faults[0].current_limit: required key is missing (expected a number > 0, or null for no "
                 "limit)"},
        BadFault{"  - {kind: current_limit_change, at: 0.5, current_limit: 0}\n",
                 "f.yaml:7: faults[0].current_limit: expected a number in (0, 1e+09] or null, got '0'"},
        // processes
        BadFault{"  - {kind: controller_restart, at: 0.5}\n",
                 "f.yaml:7: faults[0].at: expected a time after a controller_crash (the controller is running then), "
                 "got '0.5'"},
        BadFault{"  - {kind: controller_crash, at: 0.3}\n  - {kind: controller_restart, at: 0.5, memory: hot}\n",
                 "f.yaml:8: faults[1].memory: expected one of cold | warm, got 'hot'"},
        BadFault{"  - {kind: controller_crash, at: 0.3}\n  - {kind: controller_crash, at: 0.4}\n",
                 "f.yaml:8: faults[1].at: expected a time when the controller is running (it is already down or "
                 "frozen then), got '0.4'"},
        BadFault{"  - {kind: controller_crash, at: 0.3}\n  - {kind: controller_freeze, from: 0.4, to: 0.5}\n",
                 "f.yaml:8: faults[1].from: expected a time when the controller is running (it is crashed then), got "
                 "'0.4'"},
        BadFault{"  - {kind: controller_freeze, from: 0.2, to: 0.4}\n  - {kind: controller_crash, at: 0.3}\n",
                 "f.yaml:7: faults[0].to: expected a window without a controller crash or restart inside it "
                 "(faults[1] at 0.3 s), got '0.4'"},
        BadFault{"  - {kind: controller_crash, at: 0.3, memory: warm}\n",
                 "f.yaml:7: faults[0].memory: unknown key (expected one of: at, axis, kind)"},
        BadFault{"  - {kind: monitor_restart, at: 0.5}\n",
                 "f.yaml:7: faults[0].at: expected a time after a monitor_crash (the monitor is running then), got "
                 "'0.5'"},
        BadFault{"  - {kind: monitor_crash, at: 0.3}\n  - {kind: monitor_crash, at: 0.5}\n",
                 "f.yaml:8: faults[1].at: expected a time when the monitor is running (it is already down or frozen "
                 "then), got '0.5'"}));

// The order check walks time, not the file: a valid timeline listed out of order loads, and a
// second restart listed before the crash it would follow is refused (it failed mid-run before).
TEST(FaultConfig, ProcessFaultOrderIsCheckedInTimeNotInFileOrder) {
  const Scenario s = load("  - {kind: controller_crash, at: 0.3}\n  - {kind: controller_restart, at: 0.35}\n"
                          "  - {kind: controller_crash, at: 0.1}\n  - {kind: controller_restart, at: 0.15}\n");
  EXPECT_FALSE(s.faults.controller_up(120));
  EXPECT_TRUE(s.faults.controller_up(200));
  EXPECT_FALSE(s.faults.controller_up(320));
  EXPECT_TRUE(s.faults.controller_up(400));
  EXPECT_EQ(fault_error_of("  - {kind: controller_restart, at: 0.2}\n  - {kind: controller_restart, at: 0.15}\n"
                           "  - {kind: controller_crash, at: 0.1}\n"),
            "f.yaml:7: faults[0].at: expected a time after a controller_crash (the controller is running then), "
            "got '0.2'");
  EXPECT_EQ(fault_error_of("  - {kind: monitor_restart, at: 0.2}\n  - {kind: monitor_restart, at: 0.15}\n"
                           "  - {kind: monitor_crash, at: 0.1}\n"),
            "f.yaml:7: faults[0].at: expected a time after a monitor_crash (the monitor is running then), got '0.2'");
}

TEST(FaultConfig, StandbyForbidsRestartAndFreeze) {
  EXPECT_EQ(fault_error_of("  - {kind: controller_crash, at: 0.3}\n  - {kind: controller_restart, at: 0.5}\n",
                     {"controller.standby=true"}),
            "f.yaml:8: faults[1].kind: expected no controller_restart with controller.standby: true, got "
            "'controller_restart' (after a failover the standby owns doblab/command; a restarted primary would take "
            "it back with other memory)");
  EXPECT_EQ(fault_error_of("  - {kind: controller_freeze, from: 0.2, to: 0.3}\n", {"controller.standby=true"}),
            "f.yaml:7: faults[0].kind: expected no controller_freeze with controller.standby: true, got "
            "'controller_freeze' (a resumed primary would take ownership back with memory that differs from the "
            "standby's)");
}

TEST(FaultConfig, NotAListAndSetOverride) {
  EXPECT_EQ(error_of_text(kFaultBase + "faults: {kind: delay}\n"),
            "f.yaml:6: faults: expected a list of faults ({kind, from, to, ...} or {kind, at, ...}), got a mapping");
  // A fault written by --set is reported as the --set that wrote it.
  EXPECT_EQ(test::config_error_of(
                [] { load_scenario_from_string(kFaultBase, "f.yaml", {"faults=[{kind: controller_crash, at: 2.0}]"}); },
                "--set faults=[{kind: controller_crash, at: 2.0}]"),
            "--set faults: faults[0].at: expected a time before the end of the "
            "run, got '2.0' (the run has 1000 samples (duration 1 s))");
}

// A controller crash while the monitor is down, with the monitor restarted afterwards: the
// restarted monitor would fetch the controller's records of the samples it missed from a writer
// that died with the crash. Refused, naming the restart; without a restart it loads.
TEST(FaultConfig, AControllerCrashWhileTheMonitorIsDownIsRefused) {
  EXPECT_EQ(fault_error_of("  - {kind: monitor_restart, at: 0.3}\n  - {kind: controller_crash, at: 0.2}\n"
                           "  - {kind: monitor_crash, at: 0.1}\n"),
            "f.yaml:8: faults[1].at: expected a time when the monitor is running (it is down until faults[0] at 0.3 "
            "s), got '0.2' (the restarted monitor fetches what it missed from the writers' history, and a crashed "
            "controller's history dies with it)");
  EXPECT_NO_THROW(load("  - {kind: controller_crash, at: 0.2}\n  - {kind: monitor_crash, at: 0.1}\n"));
  EXPECT_NO_THROW(load("  - {kind: controller_crash, at: 0.05}\n  - {kind: monitor_crash, at: 0.1}\n"
                       "  - {kind: monitor_restart, at: 0.3}\n"));
}
