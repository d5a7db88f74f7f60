// The random fault timelines of `doblab check --chaos` (core/scenario/chaos_timeline.hpp): every one the
// loader accepts, the same for the same seed and index, and over a few hundred of them every
// fault kind, overlapping windows, out-of-order files and the hot standby all occur.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "core/scenario/chaos_timeline.hpp"
#include "core/scenario/config.hpp"

using namespace doblab;

namespace {
Scenario base() { return load_scenario_from_string(kChaosBaseScenario, "chaos-base.yaml"); }
}  // namespace

TEST(ChaosTimeline, EveryTimelineLoadsAndRepeats) {
  const Scenario s = base();
  ASSERT_EQ(s.samples(), 400);
  std::map<std::string, int> kinds;
  int standby = 0, unsorted = 0, overlapping = 0, empty = 0, monitor_after_crash = 0;
  for (std::uint64_t i = 0; i < 300; ++i) {
    const ChaosTimeline t = chaos_timeline(s, 1, i);
    EXPECT_EQ(t.faults, chaos_timeline(s, 1, i).faults) << i;
    Scenario loaded;
    ASSERT_NO_THROW(loaded = load_scenario_from_string(kChaosBaseScenario, "chaos-base.yaml", t.overrides()))
        << i << ": " << t.faults;
    const auto& f = loaded.faults.faults;
    ASSERT_EQ(f.size(), t.kinds.size());
    EXPECT_EQ(loaded.controller.standby, t.standby);
    standby += t.standby;
    empty += f.empty();
    for (const Fault& x : f) ++kinds[to_string(x.kind)];
    for (std::size_t a = 1; a < f.size(); ++a) unsorted += f[a].k_from < f[a - 1].k_from;
    // a monitor killed after a controller crash (its records written before the kill)
    bool monitor_then = false;
    for (const Fault& c : f) {
      for (const Fault& m : f) {
        monitor_then |= c.kind == FaultKind::controller_crash && m.kind == FaultKind::monitor_crash && c.k_from < m.k_from;
      }
    }
    monitor_after_crash += monitor_then;
    for (std::size_t a = 0; a < f.size(); ++a) {
      for (std::size_t b = 0; b < a; ++b) {
        overlapping += is_window(f[a].kind) && is_window(f[b].kind) && f[a].k_from < f[b].k_to && f[b].k_from < f[a].k_to;
      }
    }
  }
  for (const char* k : {"delay", "loss", "sensor_freeze", "sensor_bias", "sensor_noise", "load_pulse", "inertia_change",
                        "torque_constant_change", "current_limit_change", "controller_freeze", "controller_crash",
                        "controller_restart", "monitor_crash", "monitor_restart"}) {
    EXPECT_GE(kinds[k], 5) << k;
  }
  EXPECT_GE(standby, 30);
  EXPECT_GE(unsorted, 100);
  EXPECT_GE(overlapping, 30);
  EXPECT_GE(empty, 1);
  EXPECT_GE(monitor_after_crash, 10);
  EXPECT_NE(chaos_timeline(s, 1, 0).faults, chaos_timeline(s, 2, 0).faults);
}

// A pinned timeline: the generator's arithmetic is part of the contract (a seed names the same
// timeline on every machine, with GCC and with clang, in every version that keeps this test).
TEST(ChaosTimeline, ASeedNamesOneTimeline) {
  const ChaosTimeline t = chaos_timeline(base(), 7, 3);
  EXPECT_EQ(t.faults,
            "[{kind: monitor_crash, at: 0.255}, {kind: monitor_restart, at: 0.325}, {kind: sensor_bias, from: 0.224, "
            "to: 0.286, position: 0.01}, {kind: controller_restart, at: 0.14, memory: warm}, {kind: loss, from: "
            "0.352, to: 0.38, path: both, rate: 0.5}, {kind: sensor_bias, from: 0.148, to: 0.212, position: 0.01}, "
            "{kind: controller_crash, at: 0.089}, {kind: delay, from: 0.367, to: 0.38, path: command, samples: 29, "
            "fraction: 0.25, jitter: {distribution: uniform, scale: 3}}]");
  EXPECT_FALSE(t.standby);
  EXPECT_EQ(t.overrides().back(), "controller.standby=false");
}
