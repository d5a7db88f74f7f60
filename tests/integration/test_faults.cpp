// The fault timeline over the real middleware (docs/design.md §8): a lockstep `doblab run` with faults
// — plant-side and process faults executed by the launcher — equals `doblab simulate` with the
// same timeline bit for bit, and the fault events are the same on both sides.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/integration/run_support.hpp"

using namespace doblab;
using namespace doblab::test;

namespace {

// Fig. 6-like regulation at T_s = 1 ms with a load step: short enough for CI (600 samples).
std::string scenario(const TempDir& dir, const std::string& faults, const std::string& controller_extra = "") {
  const std::string path = dir.str() + "/faults.yaml";
  std::ofstream(path) << "name: faults\nmode: lockstep\nduration: 0.6\nsample_time: 1.0e-3\n"
                         "plant: {inertia: 0.003, torque_constant: 0.25, watchdog_samples: 20,\n"
                         "        disturbance: {load_steps: [{time: 0.05, torque: 0.2}]}}\n"
                         "controller: {nominal_inertia: 0.003, nominal_torque_constant: 0.25, dob: {bandwidth: 100},\n"
                         "             pd: {kp: 100, kd: 20}" << controller_extra << "}\n"
                         "faults: " << faults << "\n";
  return path;
}

// (k, kind, fault index) of the plant's fault and watchdog events, in order.
std::vector<std::string> fault_events(const std::string& path) {
  std::vector<std::string> out;
  std::istringstream in(read_text(path));
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    const std::string kind = j["kind"];
    if (j["source"] != "plant" || (kind.rfind("fault", 0) != 0 && kind.rfind("watchdog", 0) != 0)) continue;
    if (kind == "fault_hold") continue;  // the run's handshake, not a fault
    out.push_back(std::to_string(j["k"].get<long long>()) + " " + kind + " " +
                  (j["detail"].contains("fault") ? j["detail"]["fault"].dump() : "-"));
  }
  return out;
}

void expect_run_equals_simulate(const std::string& cfg, const std::string& extra = "") {
  TempDir run_dir, sim_dir;
  const TestDomain domain;
  const auto sim = doblab_simulate(cfg, sim_dir.str(), extra);
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto run = doblab_run(cfg, run_dir.str(), domain, extra, 120);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  const auto want = fault_events(sim_dir.str() + "/events.jsonl");
  EXPECT_FALSE(want.empty());
  EXPECT_EQ(fault_events(run_dir.str() + "/events.jsonl"), want);
  const auto summary = read_json(run_dir.str() + "/summary.json");
  EXPECT_EQ(summary.value("complete", false), true) << summary.dump(2);
  expect_nothing_left(domain);
}

}  // namespace

TEST(Faults, CombinedTimelineLockstepRunEqualsSimulate) {
  TempDir dir;
  expect_run_equals_simulate(scenario(dir,
                                      "[{kind: delay, path: command, from: 0.06, to: 0.09, samples: 1, fraction: 0.5},"
                                      " {kind: loss, path: state, from: 0.10, to: 0.15, rate: 1},"
                                      " {kind: loss, path: command, from: 0.16, to: 0.19, rate: 0.3},"
                                      " {kind: sensor_bias, from: 0.20, to: 0.30, position: 0.01},"
                                      " {kind: sensor_noise, from: 0.20, to: 0.25, velocity_std: 0.2},"
                                      " {kind: sensor_freeze, from: 0.26, to: 0.27},"
                                      " {kind: load_pulse, from: 0.28, to: 0.29, torque: 0.3},"
                                      " {kind: controller_freeze, from: 0.22, to: 0.23},"
                                      " {kind: inertia_change, at: 0.30, inertia: 0.006},"
                                      " {kind: torque_constant_change, at: 0.31, torque_constant: 0.2},"
                                      " {kind: current_limit_change, at: 0.32, current_limit: 5},"
                                      " {kind: controller_crash, at: 0.35},"
                                      " {kind: controller_restart, at: 0.40, memory: cold}]"));
}

TEST(Faults, ControllerFreezeLockstepRunEqualsSimulate) {
  TempDir dir;
  expect_run_equals_simulate(scenario(dir, "[{kind: controller_freeze, from: 0.20, to: 0.26}]"));
}

TEST(Faults, ControllerCrashAndColdRestartLockstepRunEqualsSimulate) {
  TempDir dir;
  const std::string cfg = scenario(dir, "[{kind: controller_crash, at: 0.20}, {kind: controller_restart, at: 0.25}]");
  expect_run_equals_simulate(cfg);
}

TEST(Faults, KillShortcutIsACrashEntryOfTheTimeline) {
  TempDir dir, run_dir, sim_dir;
  const std::string cfg = scenario(dir, "[]");
  const TestDomain domain;
  ASSERT_EQ(doblab_simulate(cfg, sim_dir.str(), "--set 'faults=[{kind: controller_crash, at: 0.2}]'").exit_code, 0);
  const auto run = doblab_run(cfg, run_dir.str(), domain, "--kill controller@0.2", 120);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  const std::vector<std::string> want{"200 fault 0", "219 watchdog_trip -"};
  EXPECT_EQ(fault_events(run_dir.str() + "/events.jsonl"), want);
  EXPECT_NE(read_text(run_dir.str() + "/launcher.jsonl").find("\"action\":\"kill\""), std::string::npos);
  expect_nothing_left(domain);
}

TEST(Faults, ProcessFaultsNeedTheLauncher) {
  // A standalone plant cannot execute a crash: it says so instead of waiting forever.
  TempDir dir;
  const TestDomain domain;
  const std::string cfg = scenario(dir, "[{kind: controller_crash, at: 0.2}]");
  const auto r = run_command("timeout -k 5 60 " + bin("doblab-plant") + " --config " + cfg +
                             " --no-monitor --match-timeout 2 --set network.domain=" + std::to_string(domain) + " 2>&1");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no doblab launcher in the session (the process faults of `faults:` are executed by `doblab run`)"), std::string::npos) << r.output;
}

namespace {
// max |I| commanded on samples [from, to) of a trajectory.csv (column `current`).
double max_abs_current(const std::string& csv, long from, long to) {
  std::istringstream in(read_text(csv));
  std::string line;
  std::getline(in, line);  // header: k,t,q_ref,q,qdot,current,...
  double m = 0.0;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(row, cell, ',')) cells.push_back(cell);
    const long k = std::stol(cells[0]);
    if (k >= from && k < to) m = std::max(m, std::abs(std::stod(cells[5])));
  }
  return m;
}
}  // namespace

TEST(Faults, WarmRestartEqualsSimulateAndHasASmallerCurrentTransientThanCold) {
  // Crash at 0.15 s with the 0.2 N·m load carried by τ̂, restart 10 samples later.
  double transient[2] = {0, 0};
  for (int warm = 0; warm < 2; ++warm) {
    TempDir dir, run_dir, sim_dir;
    const TestDomain domain;
    const std::string cfg = scenario(dir, std::string("[{kind: controller_crash, at: 0.15}, {kind: controller_restart, "
                                                      "at: 0.16, memory: ") + (warm ? "warm" : "cold") + "}]");
    ASSERT_EQ(doblab_simulate(cfg, sim_dir.str()).exit_code, 0);
    const auto run = doblab_run(cfg, run_dir.str(), domain, "", 120);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
    if (warm) {  // the checkpoint the launcher handed over: the last state answered before the crash
      const auto cp = nlohmann::json::parse(read_text(run_dir.str() + "/checkpoint-1.json"));
      EXPECT_EQ(cp["k"], 149);
      EXPECT_EQ(cp["state"].size(), 7u);
    }
    transient[warm] = max_abs_current(run_dir.str() + "/trajectory.csv", 160, 200);
    expect_nothing_left(domain);
  }
  std::cout << "restart transient max |I|: cold " << transient[0] << " A, warm " << transient[1] << " A\n";
  EXPECT_LT(transient[1], 0.5 * transient[0]);
}

TEST(Faults, HotStandbyTakesOverAndTheLockstepRunEqualsTheFaultFreeOne) {
  TempDir dir, run_dir, sim_dir;
  const TestDomain domain;
  const std::string cfg = scenario(dir, "[{kind: controller_crash, at: 0.3}]", ", standby: true");
  ASSERT_EQ(doblab_simulate(cfg, sim_dir.str(), "--set 'faults=[]'").exit_code, 0);  // no fault at all
  const auto run = doblab_run(cfg, run_dir.str(), domain, "", 120);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  EXPECT_NE(run.output.find("standby=exit code 0"), std::string::npos) << run.output;
  const std::string events = read_text(run_dir.str() + "/events.jsonl");
  EXPECT_NE(events.find("\"kind\":\"takeover\""), std::string::npos);
  EXPECT_EQ(events.find("\"kind\":\"watchdog_trip\""), std::string::npos);
  expect_nothing_left(domain);
}

TEST(Faults, HotStandbyTakeoverInRealtimeIsMeasuredAndReported) {
  TempDir dir, run_dir;
  const TestDomain domain;
  const std::string cfg = scenario(dir, "[{kind: controller_crash, at: 0.3}]", ", standby: true");
  const auto run = doblab_run(cfg, run_dir.str(), domain, "--set mode=realtime", 120);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // The gap the takeover left: at least one sample, and bounded by the 100 ms command lease
  // plus scheduling slack (never the rest of the run).
  const auto pos = run.output.find("longest gap without a valid command: ");
  ASSERT_NE(pos, std::string::npos) << run.output;
  const long gap = std::stol(run.output.substr(pos + 37));
  std::cout << "realtime takeover gap: " << gap << " samples\n";
  EXPECT_GE(gap, 1);
  EXPECT_LT(gap, 250);
  EXPECT_NE(read_text(run_dir.str() + "/events.jsonl").find("\"kind\":\"takeover\""), std::string::npos);
  expect_nothing_left(domain);
}
