// The fault timeline as the core models it (docs/design.md §8): link windows, sensor faults, load
// pulses, plant parameter changes, controller crash/freeze/restart and the hot standby, with
// the events each produces. Numbers, not "it runs".
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <sstream>

#include "core/scenario/config.hpp"
#include "core/loop/link_model.hpp"
#include "core/runtime/event_log.hpp"
#include "core/loop/sensor_faults.hpp"
#include "core/runtime/simulator.hpp"

using namespace doblab;

namespace {

// Fig. 6-like regulation at T_s = 1 ms: 400 samples, a load step at 0.05 s.
std::string base(const std::string& faults, const std::string& extra = "") {
  return "name: faults\nduration: 0.4\nsample_time: 1.0e-3\n"
         "plant: {inertia: 0.003, torque_constant: 0.25, watchdog_samples: 20,\n"
         "        disturbance: {load_steps: [{time: 0.05, torque: 0.2}]}}\n"
         "controller: {nominal_inertia: 0.003, nominal_torque_constant: 0.25, dob: {bandwidth: 100},\n"
         "             pd: {kp: 100, kd: 20}" + extra + "}\n"
         "faults: " + faults + "\n";
}

Scenario scenario(const std::string& faults, const std::string& extra = "") {
  return load_scenario_from_string(base(faults, extra), "t.yaml");
}

struct Events {
  std::ostringstream text;
  runtime::EventLog plant{text, "plant"}, controller{text, "controller"};
  // (kind, k) of every line, in order
  std::vector<std::pair<std::string, std::int64_t>> list() const {
    std::vector<std::pair<std::string, std::int64_t>> out;
    std::istringstream in(text.str());
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line);
      out.emplace_back(j["kind"].get<std::string>(), j["k"].get<std::int64_t>());
    }
    return out;
  }
};

double max_abs_current(const SimulationResult& r, std::int64_t from, std::int64_t to) {
  double m = 0.0;
  for (std::int64_t k = from; k < to; ++k) m = std::max(m, std::abs(r.samples[static_cast<std::size_t>(k)].controller.current));
  return m;
}

}  // namespace

TEST(FaultModel, DelayWindowReplacesThePathDelayOnlyInsideIt) {
  const Scenario s = load_scenario_from_string(
      base("[{kind: delay, path: command, from: 0.010, to: 0.020, samples: 2, fraction: 0.25}]") +
          "network: {command_delay: {samples: 1}}\n",
      "t.yaml");
  LinkModel with = LinkModel::of(s, FaultPath::command);
  for (std::int64_t k = 0; k < 30; ++k) {
    const LinkDecision d = with.next();
    EXPECT_EQ(d.delay_samples, (k >= 10 && k < 20) ? 2.25 : 1.0) << k;
    EXPECT_FALSE(d.lost);
  }
  LinkModel state = LinkModel::of(s, FaultPath::state);  // the other path is untouched
  for (int k = 0; k < 30; ++k) EXPECT_EQ(state.next().delay_samples, 0.0);
}

TEST(FaultModel, LossWindowPartitionsAndLeavesTheBaseStreamAlone) {
  const Scenario plain = load_scenario_from_string(base("[]") + "network: {loss: {state: 0.3}}\n", "t.yaml");
  const Scenario cut = load_scenario_from_string(
      base("[{kind: loss, path: both, from: 0.100, to: 0.150, rate: 1}]") + "network: {loss: {state: 0.3}}\n", "t.yaml");
  LinkModel a = LinkModel::of(plain, FaultPath::state), b = LinkModel::of(cut, FaultPath::state);
  int lost_outside = 0;
  for (std::int64_t k = 0; k < 400; ++k) {
    const LinkDecision da = a.next(), db = b.next();
    if (k >= 100 && k < 150) {
      EXPECT_TRUE(db.lost) << k;
    } else {
      EXPECT_EQ(da.lost, db.lost) << k;  // same base draws outside the window
      lost_outside += db.lost;
    }
  }
  EXPECT_NEAR(lost_outside / 350.0, 0.3, 0.08);
  // rate 0.5 loses about half of the window
  const Scenario half = scenario("[{kind: loss, path: state, from: 0.0, to: 0.4, rate: 0.5}]");
  LinkModel h = LinkModel::of(half, FaultPath::state);
  int lost = 0;
  for (int k = 0; k < 400; ++k) lost += h.next().lost;
  EXPECT_NEAR(lost / 400.0, 0.5, 0.08);
}

TEST(FaultModel, SensorBiasNoiseAndFreeze) {
  const Scenario s = scenario(
      "[{kind: sensor_bias, from: 0.010, to: 0.020, position: 0.01, velocity: -2},"
      " {kind: sensor_freeze, from: 0.030, to: 0.040},"
      " {kind: sensor_noise, from: 0.100, to: 0.400, velocity_std: 0.5}]");
  SensorFaults f(s.faults, 1);
  double sum = 0.0, sum_sq = 0.0;
  for (std::int64_t k = 0; k < 400; ++k) {
    const Measurement in{static_cast<double>(k), 10.0 * static_cast<double>(k)};
    const Measurement out = f.apply(k, in);
    if (k >= 10 && k < 20) {
      EXPECT_EQ(out.q, in.q + 0.01);
      EXPECT_EQ(out.v, in.v - 2.0);
    } else if (k >= 30 && k < 40) {
      EXPECT_EQ(out.q, 29.0);  // held at the last sample before the window
      EXPECT_EQ(out.v, 290.0);
    } else if (k >= 100) {
      EXPECT_EQ(out.q, in.q);
      sum += out.v - in.v;
      sum_sq += (out.v - in.v) * (out.v - in.v);
    } else {
      EXPECT_EQ(out.q, in.q);
      EXPECT_EQ(out.v, in.v);
    }
  }
  const double mean = sum / 300.0, std = std::sqrt(sum_sq / 300.0 - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(std, 0.5, 0.08);
}

TEST(FaultModel, LoadPulseAddsItsTorqueOnItsSamplesOnly) {
  const SimulationResult r = simulate(scenario("[{kind: load_pulse, from: 0.25, to: 0.27, torque: 0.3}]"));
  const SimulationResult r0 = simulate(scenario("[]"));
  for (std::size_t k = 240; k < 280; ++k) {
    const double extra = r.samples[k].plant.tau_dis - 0.2;
    EXPECT_DOUBLE_EQ(extra, (k >= 250 && k < 270) ? 0.3 : 0.0) << k;
  }
  for (std::size_t k = 0; k < 250; ++k) ASSERT_EQ(r.samples[k].plant.q, r0.samples[k].plant.q) << k;
  EXPECT_NE(r.samples[270].plant.q, r0.samples[270].plant.q);
}

TEST(FaultModel, InertiaChangeActsFromItsSampleOn) {
  // Controller crashed from the start: no current, so Δq̇ per sample = −τ_load·T_s/J_m exactly.
  const Scenario s = scenario(
      "[{kind: controller_crash, at: 0.0}, {kind: inertia_change, at: 0.2, inertia: 0.006}]");
  const SimulationResult r = simulate(s);
  auto dv = [&](std::size_t k) { return r.samples[k + 1].plant.qdot - r.samples[k].plant.qdot; };
  EXPECT_NEAR(dv(100), -0.2 * 1e-3 / 0.003, 1e-12);
  EXPECT_NEAR(dv(199), -0.2 * 1e-3 / 0.003, 1e-12);
  EXPECT_NEAR(dv(200), -0.2 * 1e-3 / 0.006, 1e-12);  // J_m doubled at k = 200
  EXPECT_NEAR(dv(300), -0.2 * 1e-3 / 0.006, 1e-12);
}

TEST(FaultModel, TorqueConstantAndCurrentLimitChanges) {
  const SimulationResult a = simulate(scenario("[{kind: current_limit_change, at: 0.1, current_limit: 0.5}]"));
  for (std::size_t k = 100; k < 400; ++k) EXPECT_LE(std::abs(a.samples[k].plant.current_applied), 0.5) << k;
  double before = 0;
  for (std::size_t k = 0; k < 100; ++k) before = std::max(before, std::abs(a.samples[k].plant.current_applied));
  EXPECT_GT(before, 0.5);
  const SimulationResult b = simulate(scenario("[{kind: torque_constant_change, at: 0.2, torque_constant: 0.125}]"));
  const SimulationResult c = simulate(scenario("[]"));
  for (std::size_t k = 0; k <= 200; ++k) ASSERT_EQ(b.samples[k].plant.q, c.samples[k].plant.q) << k;
  EXPECT_NE(b.samples[210].plant.q, c.samples[210].plant.q);
}

TEST(FaultModel, CrashTripsTheWatchdogAfterItsHorizonAndARestartRecovers) {
  Events ev;
  const SimulationResult r =
      simulate(scenario("[{kind: controller_crash, at: 0.1}, {kind: controller_restart, at: 0.2}]"), true, &ev.plant,
               &ev.controller);
  const std::vector<std::pair<std::string, std::int64_t>> want{
      {"fault", 100}, {"watchdog_trip", 119}, {"fault", 200}, {"watchdog_recover", 200}};
  EXPECT_EQ(ev.list(), want);
  for (std::size_t k = 100; k < 200; ++k) EXPECT_FALSE(r.samples[k].command_delivered) << k;
  for (std::size_t k = 120; k < 200; ++k) EXPECT_EQ(r.samples[k].plant.current_applied, 0.0) << k;  // safe state
  EXPECT_TRUE(r.samples[200].command_delivered);
  EXPECT_EQ(r.commands_lost, 100);
}

TEST(FaultModel, WarmRestartHasASmallerCurrentTransientThanCold) {
  // Crash at 0.15 s (load step of 0.2 N·m on since 0.05 s: the DOb carries τ̂ ≈ 0.2), restart at
  // 0.16 s (inside the watchdog horizon). Cold: τ̂ and the filters start from zero.
  const SimulationResult cold =
      simulate(scenario("[{kind: controller_crash, at: 0.15}, {kind: controller_restart, at: 0.16, memory: cold}]"));
  const SimulationResult warm =
      simulate(scenario("[{kind: controller_crash, at: 0.15}, {kind: controller_restart, at: 0.16, memory: warm}]"));
  const double i_cold = max_abs_current(cold, 160, 200), i_warm = max_abs_current(warm, 160, 200);
  EXPECT_NEAR(warm.samples[160].controller.tau_hat, 0.2, 0.05);  // the remembered load estimate (cold: 0.81)
  EXPECT_LT(i_warm, 0.5 * i_cold) << "warm " << i_warm << " A, cold " << i_cold << " A";
  std::cout << "restart transient: max |I| warm " << i_warm << " A, cold " << i_cold << " A\n";
}

TEST(FaultModel, FreezeAnswersNothingAndResumesWithTheSameMemory) {
  Events ev;
  const SimulationResult r =
      simulate(scenario("[{kind: controller_freeze, from: 0.1, to: 0.105}]"), true, &ev.plant, &ev.controller);
  const std::vector<std::pair<std::string, std::int64_t>> want{{"fault_start", 100}, {"fault_end", 105}};
  EXPECT_EQ(ev.list(), want);
  for (std::size_t k = 100; k < 105; ++k) EXPECT_FALSE(r.samples[k].command_delivered);
  EXPECT_TRUE(r.samples[105].command_delivered);
  // A freeze equals a warm crash/restart on the same samples.
  const SimulationResult w =
      simulate(scenario("[{kind: controller_crash, at: 0.1}, {kind: controller_restart, at: 0.105, memory: warm}]"));
  for (std::size_t k = 0; k < 400; ++k) ASSERT_EQ(r.samples[k].plant.q, w.samples[k].plant.q) << k;
}

TEST(FaultModel, HotStandbyMakesAPrimaryCrashInvisible) {
  const SimulationResult ref = simulate(scenario("[]", ", standby: true"));
  const SimulationResult r = simulate(scenario("[{kind: controller_crash, at: 0.1}]", ", standby: true"));
  ASSERT_EQ(r.samples.size(), ref.samples.size());
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    ASSERT_EQ(r.samples[k].plant.q, ref.samples[k].plant.q) << k;
    ASSERT_EQ(r.samples[k].controller.current, ref.samples[k].controller.current) << k;
  }
  const SimulationResult alone = simulate(scenario("[{kind: controller_crash, at: 0.1}]"));
  EXPECT_NE(alone.samples[150].plant.q, ref.samples[150].plant.q);
}

TEST(FaultModel, WindowEventsCarryTheirTimes) {
  Events ev;
  simulate(scenario("[{kind: sensor_bias, from: 0.0104, to: 0.0196, position: 0.001},"
                    " {kind: delay, path: state, from: 0.39, to: 5.0, samples: 1}]"),
           true, &ev.plant, &ev.controller);
  // k = round(t/T_s): 0.0104 → 10, 0.0196 → 20; a window past the end has no fault_end.
  const std::vector<std::pair<std::string, std::int64_t>> want{
      {"fault_start", 10}, {"fault_end", 20}, {"fault_start", 390}};
  EXPECT_EQ(ev.list(), want);
}
