// Multi-process tests: real doblab-plant, doblab-controller and doblab-monitor processes over Fast
// DDS on the loopback profile, each on a domain of its own, every wait bounded.
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/rundir/run_output.hpp"
#include "tests/integration/run_support.hpp"
#include "transport/participant.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"

using namespace doblab;
using namespace doblab::test;
using nlohmann::json;

class LockstepEqualsSimulate : public ::testing::TestWithParam<std::string> {};

TEST_P(LockstepEqualsSimulate, BitForBit) {
  TempDir run_dir, sim_dir;
  const TestDomain domain;
  const auto sim = doblab_simulate(fig6(), sim_dir.str(), GetParam());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto run = doblab_run(fig6(), run_dir.str(), domain, GetParam());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  const json s = read_json(run_dir.str() + "/summary.json");
  EXPECT_EQ(s["samples"], 10000);
  EXPECT_EQ(s["timing"]["samples_received"], s["timing"]["samples_published"]);
  EXPECT_EQ(s["timing"]["deadline_misses"], 0);
  EXPECT_EQ(s["plant"]["commands_lost_by_model"], read_json(sim_dir.str() + "/summary.json")["commands_lost"]);
  EXPECT_EQ(s["timing"]["rejected_samples"], 0);
  EXPECT_EQ(read_json(sim_dir.str() + "/summary.json")["rms_error"], s["rms_error"]);
  expect_nothing_left(domain);
}

INSTANTIATE_TEST_SUITE_P(Delays, LockstepEqualsSimulate,
                         ::testing::Values("", "--set network.command_delay.samples=1",
                                           "--set network.command_delay.fraction=0.5",
                                           // the paper's z^-d L_o: a fractional position delay with a loop delay
                                           "--set 'plant.sensor.position_delay={samples: 2, fraction: 0.3}'"
                                           " --set network.command_delay.fraction=0.4",
                                           // the seeded delay line: jitter, sub-sample state delay, burst loss
                                           "--set 'network.command_delay.jitter={distribution: uniform, scale: 1.5}'"
                                           " --set network.state_delay.fraction=0.3 --set network.loss.command=0.05"
                                           " --set network.loss.state=0.03 --set network.loss.model=gilbert_elliott"));

TEST(Distributed, LockstepDivergingCaseMatchesSimulateUpToDivergence) {
  TempDir run_dir, sim_dir;
  const TestDomain domain;
  const std::string cfg = paper("fig6_regulation_g22000.yaml");
  ASSERT_EQ(doblab_simulate(cfg, sim_dir.str()).exit_code, 0);
  const auto run = doblab_run(cfg, run_dir.str(), domain);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  const json s = read_json(run_dir.str() + "/summary.json");
  EXPECT_TRUE(s["diverged"].get<bool>());
  EXPECT_LT(s["samples"].get<int>(), 10000);
}

TEST(Distributed, Realtime1kHzFor5Seconds) {
  TempDir dir;
  const TestDomain domain;
  const auto run = doblab_run(fig6(), dir.str(), domain,
                              "--set mode=realtime --set sample_time=1e-3 --set duration=5");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json s = read_json(dir.str() + "/summary.json");
  EXPECT_EQ(s["samples"], 5000);
  EXPECT_FALSE(s["diverged"].get<bool>());
  const json& t = s["timing"];
  EXPECT_EQ(t["samples_received"], t["samples_published"]);
  EXPECT_EQ(t["samples_published"], 5000);
  for (const char* key : {"p50", "p90", "p99", "p99_9", "max"}) {
    EXPECT_GT(t["command_latency_us"][key].get<double>(), 0.0) << key;
  }
  EXPECT_TRUE(t.contains("deadline_misses"));
  EXPECT_TRUE(t.contains("rejected_samples"));
  EXPECT_TRUE(t.contains("watchdog_trips"));
  EXPECT_TRUE(s["plant"].contains("scheduling"));
  // The loop regulates: the step settles near 1 rad despite the load step at 0.5 s.
  const auto rows = read_trajectory_csv(dir.str() + "/trajectory.csv");
  ASSERT_EQ(rows.size(), 5000u);
  EXPECT_NEAR(rows.back().q, 1.0, 0.02);
  const std::string timing = read_text(dir.str() + "/timing.csv");
  EXPECT_EQ(std::count(timing.begin(), timing.end(), '\n'), 5001);
  // Calibrated first (the bare middleware at this T_s on this host), and the report puts the
  // run's deadline misses (summary.json's, to the printed digits) against it.
  const std::string cal = "calibration: a bare Fast DDS exchange every T_s = 0.001 s overran ";
  const auto at = run.output.find(cal);
  ASSERT_NE(at, std::string::npos) << run.output;
  const double bare = std::stod(run.output.substr(at + cal.size()));
  EXPECT_GE(bare, 0.0);
  EXPECT_LE(bare, 100.0);
  char misses[64];
  std::snprintf(misses, sizeof misses, "  deadline misses %.3f %%", t["deadline_miss_pct"].get<double>());
  const auto line = run.output.rfind(misses);
  ASSERT_NE(line, std::string::npos) << misses << "\n" << run.output;
  const std::string rest = run.output.substr(line + std::strlen(misses));
  if (rest.rfind(" against ", 0) == 0) {
    EXPECT_NEAR(std::stod(rest.substr(9)), bare, 0.05 + 1e-9) << rest;  // the same figure, printed %.1f before
    EXPECT_NE(rest.find("% of the bare middleware before the run (ratio "), std::string::npos) << rest;
  } else {
    EXPECT_EQ(bare, 0.0) << rest;
    EXPECT_EQ(rest.rfind("; the bare middleware overran none of its periods", 0), 0u) << rest;
  }
  expect_nothing_left(domain);
}

// A realtime 1 kHz run whose commands take effect 0.99 samples after their state plus the
// middleware's round trip (≥ 10 µs on any machine: p50 72 µs here): nearly all land after the
// end of the interval they were due in (late). Their latency counts: the figure is the loop's
// (≥ 0.99 ms), not the on-time few's, which stand beside it, labelled; the terminal says both.
// (With 0.9 samples only 3 % are late on this machine: 900 + 72 µs < 1 ms.)
TEST(Distributed, RealtimeLatencyCountsTheLateCommands) {
  TempDir dir;
  const TestDomain domain;
  const auto run = doblab_run(fig6(), dir.str(), domain,
                              "--set mode=realtime --set sample_time=1e-3 --set duration=1 "
                              "--set network.command_delay.fraction=0.99 --no-calibration");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output.find("calibration"), std::string::npos) << run.output;  // --no-calibration
  const json t = read_json(dir.str() + "/summary.json")["timing"];
  EXPECT_GE(t["command_latency_us"]["p50"].get<double>(), 990.0) << t.dump();
  EXPECT_GT(t["late_fraction"].get<double>(), 0.5) << t.dump();
  // Every applied command has its latency (the loop may diverge at this delay; what was applied
  // counts): the late ones are most of them, the on-time figure a small labelled remainder.
  const auto all = t["command_latency_us"]["count"].get<std::int64_t>();
  EXPECT_GE(all, 100) << t.dump();
  EXPECT_GT(2 * t["commands_late"].get<std::int64_t>(), all) << t.dump();
  ASSERT_TRUE(t["command_latency_on_time_us"].is_object()) << t.dump();
  EXPECT_LT(2 * t["command_latency_on_time_us"]["count"].get<std::int64_t>(), all) << t.dump();
  EXPECT_NE(t["command_latency_source"].get<std::string>().find("on time or late"), std::string::npos);
  EXPECT_NE(run.output.find("on time only (censored)"), std::string::npos) << run.output;
  expect_nothing_left(domain);
}

TEST(Distributed, KilledControllerTripsTheWatchdog) {
  TempDir dir;
  const std::string segments_before = run_command("ls /dev/shm | grep fast_ | sort").output;
  const TestDomain domain;
  const auto run = doblab_run(fig6(), dir.str(), domain, "--kill controller@0.3");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("killed doblab-controller"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("watchdog trips 1"), std::string::npos) << run.output;
  const json s = read_json(dir.str() + "/summary.json");
  EXPECT_EQ(s["timing"]["watchdog_trips"], 1);
  // The trip event: recorded, within watchdog_samples of the kill.
  const std::string events = read_text(dir.str() + "/events.jsonl");
  const auto at = events.find("\"watchdog_trip\"");
  ASSERT_NE(at, std::string::npos) << events;
  std::int64_t trip_k = -1;
  std::stringstream lines(events);
  for (std::string line; std::getline(lines, line);) {
    const json e = json::parse(line);
    if (e["kind"] == "watchdog_trip") trip_k = e["k"].get<std::int64_t>();
  }
  const auto rows = read_trajectory_csv(dir.str() + "/trajectory.csv");
  ASSERT_EQ(rows.size(), 10000u);
  // Last sample whose command reached the plant: timing.csv has its latency (−1 when none).
  std::int64_t last_answered = -1;
  std::stringstream timing(read_text(dir.str() + "/timing.csv"));
  std::string line;
  std::getline(timing, line);
  while (std::getline(timing, line)) {
    long long k = 0;
    double t = 0, latency = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%lf,%lf", &k, &t, &latency), 3) << line;
    if (latency >= 0) last_answered = k;
  }
  // Killed at t = 0.3 s (k = 3000), timed from the session's progress (every 2 ms of wall time,
  // ~40 samples here; a loaded machine adds its latency): exact process faults are the fault
  // timeline's job.
  EXPECT_GE(last_answered, 2990);
  EXPECT_LE(last_answered, 3400);
  EXPECT_EQ(trip_k, last_answered + 20) << "trip must come exactly watchdog_samples after the last command";
  for (const auto& r : rows) {
    if (r.k > trip_k) {
      ASSERT_EQ(r.current_applied, 0.0) << "at k=" << r.k;
    }
  }
  expect_nothing_left(domain);
  // The killed node's data-sharing segments are removed by the launcher.
  EXPECT_EQ(run_command("ls /dev/shm | grep fast_ | sort").output, segments_before);
}

TEST(Distributed, BadConfigFailsEveryProcessWithTheMessage) {
  TempDir dir;
  const std::string bad = " --set controller.dob.bandwidth=-5";
  const std::string expected = "controller.dob.bandwidth: expected a number in (0, 1e+10]";
  for (const std::string node : {"doblab-plant", "doblab-controller", "doblab-monitor"}) {
    const auto r = run_command("timeout 30 " + bin(node) + " --config " + fig6() + bad);
    EXPECT_EQ(r.exit_code, 2) << node << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << node << ": " << r.output;
  }
  const auto r = run_command("timeout 30 " + doblab_bin() + " run " + fig6() + " --out " + dir.str() + bad);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--set controller.dob.bandwidth"), std::string::npos) << r.output;
  EXPECT_NE(run_command("pgrep -f 'dob.bandwidth=-[5]'").exit_code, 0);
}

TEST(Distributed, MissingPeersAreNamed) {
  const TestDomain domain;
  auto r = run_command("timeout 30 " + bin("doblab-plant") + " --config " + fig6() +
                       " --match-timeout 1 --set network.domain=" + std::to_string(domain));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no doblab-controller joined the session"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nobody else was seen on domain"), std::string::npos) << r.output;
  {  // a stranger on the domain is named, with the terminal escape in its name written out
    const transport::Participant stranger(domain, "loopback", "evil\x1b[2Jname");
    r = run_command("timeout 30 " + bin("doblab-plant") + " --config " + fig6() + " --match-timeout 3 --set network.domain=" +
                    std::to_string(domain) + " 2>&1");
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find("seen: 'evil\\x1B[2Jname': not a doblab node"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
  }
  const auto c = run_command("timeout 30 " + bin("doblab-controller") + " --config " + fig6() +
                             " --match-timeout 1 --set network.domain=" + std::to_string(domain));
  EXPECT_EQ(c.exit_code, 3) << c.output;
  EXPECT_NE(c.output.find("doblab-controller: no doblab session on domain"), std::string::npos) << c.output;
}

// A match timeout says what was on the domain: here a controller of the same session but another
// scenario, which refuses the plant's (exit 2) while the plant waits for a controller in vain.
TEST(Distributed, AMatchTimeoutSaysWhatWasSeenOnTheDomain) {
  const TestDomain domain;
  TempDir dir;
  const std::string common = " --config " + fig6() + " --run-id 7a7a --match-timeout 4 --set network.domain=" + std::to_string(domain);
  const std::string plant_log = dir.str() + "/plant.log";
  const auto c = run_command("timeout 30 " + bin("doblab-plant") + common + " > " + plant_log + " 2>&1 & sleep 0.5; timeout 30 " +
                             bin("doblab-controller") + common + " --set controller.pd.kp=999 2>&1; wait");
  EXPECT_NE(c.output.find("runs another scenario"), std::string::npos) << c.output;
  const std::string plant = read_text(plant_log);
  EXPECT_NE(plant.find("no doblab-controller joined the session within 4 s"), std::string::npos) << plant;
  EXPECT_NE(plant.find("seen: 'doblab-controller' (controller): this session but another scenario (digest"), std::string::npos)
      << plant;
}

TEST(Distributed, LauncherNamesADeadNodeAndStopsTheOthers) {
  TempDir dir;
  const TestDomain domain;
  CommandResult run;
  std::thread launcher([&] { run = doblab_run(fig6(), dir.str(), domain, "--set duration=20"); });
  // The controller that our launcher started (its command line carries our domain).
  const std::string pid = wait_for_pid("doblab-controller .*network.domain=" + std::to_string(domain) + "( |$)");
  ASSERT_FALSE(pid.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(::kill(std::stoi(pid), SIGSEGV), 0);  // a simulated crash
  launcher.join();
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("doblab-controller died unexpectedly (signal 11"), std::string::npos) << run.output;
  expect_nothing_left(domain);
}

TEST(Distributed, InterruptStopsEveryNodeCleanly) {
  TempDir dir;
  const TestDomain domain;
  CommandResult run;
  std::thread launcher([&] {
    run = doblab_run(fig6(), dir.str(), domain, "--set mode=realtime --set sample_time=1e-3 --set duration=30");
  });
  // Our launcher: the `doblab run` process carrying our domain (anchored: not the `timeout`
  // wrapper whose command line also names it).
  const std::string pid = wait_for_pid(std::string("^").append(doblab_bin()) + " run .*network.domain=" + std::to_string(domain) + "( |$)");
  ASSERT_FALSE(pid.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ASSERT_EQ(::kill(std::stoi(pid), SIGINT), 0);  // what Ctrl-C delivers
  launcher.join();
  EXPECT_EQ(run.exit_code, 130) << run.output;
  EXPECT_NE(run.output.find("interrupted"), std::string::npos) << run.output;
  // The nodes flushed: the monitor has every sample the plant published, and the plant's record.
  const json s = read_json(dir.str() + "/summary.json");
  EXPECT_GT(s["samples"].get<int>(), 0);
  EXPECT_LT(s["samples"].get<int>(), 30000);
  EXPECT_EQ(s["timing"]["samples_received"], s["timing"]["samples_published"]);
  expect_nothing_left(domain);
}

TEST(Distributed, WithoutMonitorTheSummaryHoldsTheNodesEndRecords) {
  TempDir dir;
  const TestDomain domain;
  const auto run = doblab_run(fig6(), dir.str(), domain, "--no-monitor --set duration=0.5");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json s = read_json(dir.str() + "/summary.json");
  EXPECT_FALSE(s["monitor"].get<bool>());
  EXPECT_EQ(s["plant"]["samples"], 5000);
  EXPECT_EQ(s["plant"]["commands_applied"], 5000);
  EXPECT_EQ(s["controller"]["steps"], 5000);
  EXPECT_GT(s["plant"]["steps_per_second"].get<double>(), 0.0);
  expect_nothing_left(domain);
}

TEST(Distributed, DemoPredictsObservesAndMatchesTheReference) {
  TempDir dir;
  const TestDomain domain;
  const auto r = run_command("timeout -k 10 240 " + doblab_bin() + " demo --out " + dir.str() +
                             " --set network.domain=" + std::to_string(domain));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("x = αgT_s = 0.1; inner pole 0.9"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("verdict: every constraint met"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("telemetry samples received 10000 of 10000 published"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bit for bit: yes"), std::string::npos) << r.output;
  expect_nothing_left(domain);
}
