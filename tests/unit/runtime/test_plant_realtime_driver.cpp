// PlantRealtimeDriver (core/runtime/plant_realtime_driver.hpp) on in-process ports with a fake
// clock: absolute deadlines, overrun counting, the command-path delay, the order "state j, then
// the telemetry of j−1".
#include <gtest/gtest.h>

#include <sstream>

#include "core/runtime/plant_realtime_driver.hpp"
#include "tests/unit/runtime/driver_fakes.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;

namespace {


constexpr std::int64_t kTs = 100'000;  // T_s = 1e-4 s
constexpr std::int64_t kStart = 1'000'000'000;

// A fake controller answers state k (stamped d_k) with I = 0.1·(k+1), arriving reply_ns later.
struct RealtimeRig {
  explicit RealtimeRig(std::vector<std::string> overrides)
      : s(test::paper_scenario("fig6_regulation.yaml", [&] {
          overrides.push_back("mode=realtime");
          return overrides;
        }())) {
    clock.now = kStart;
    states.trace = telemetry.trace = &trace;
    states.name = "state";
    telemetry.name = "telemetry";
    states.then = [this](const StateMsg& st) {
      inbox.add({kAxis, st.k, 0.1 * static_cast<double>(st.k + 1), st.stamp_ns, 0}, st.stamp_ns + reply_ns);
    };
  }
  std::int64_t deadline(std::int64_t j) const { return kStart + PlantRealtimeDriver::kStartDelayNs + j * kTs; }

  Scenario s;
  test::FakeClock clock;
  test::ScheduledInbox<CommandMsg> inbox{clock};
  test::Recorder<StateMsg> states;
  test::Recorder<TelemetryRecord> telemetry;
  std::vector<std::string> trace;
  test::FakePeers peers;
  test::Progress progress;
  test::EventLog events;
  std::ostringstream log;
  std::int64_t reply_ns = 30'000;
  PlantEngine engine{s, events, false};
  PlantPorts ports{clock, states, telemetry, peers, progress, events, log};
  PlantRealtimeDriver driver{s, engine, ports, inbox};
};

}  // namespace

TEST(PlantRealtimeDriver, SleepsToAbsoluteDeadlinesAndCountsOverrunsBeyondOnePeriod) {
  RealtimeRig r({"duration=0.001", "realtime.spin_us=0"});  // 10 samples
  // Period 3 wakes 150 µs late (> T_s: an overrun), period 6 wakes 60 µs late (not one).
  r.clock.late = [&](std::int64_t d) { return d == r.deadline(3) ? 150'000 : d == r.deadline(6) ? 60'000 : 0; };
  ASSERT_EQ(r.driver.run(), 0);
  ASSERT_GE(r.clock.sleeps.size(), 10u);
  for (std::size_t j = 0; j < r.clock.sleeps.size(); ++j) EXPECT_EQ(r.clock.sleeps[j], r.deadline(static_cast<std::int64_t>(j)));
  EXPECT_EQ(r.engine.stats().overruns, 1);
  // States are stamped with their deadline; the period error is wake − deadline.
  ASSERT_EQ(r.states.sent.size(), 10u);
  EXPECT_EQ(r.states.sent[4].stamp_ns, r.deadline(4));
  ASSERT_EQ(r.telemetry.sent.size(), 10u);
  EXPECT_EQ(r.telemetry.sent[3].period_error_ns, 150'000);
  EXPECT_EQ(r.telemetry.sent[6].period_error_ns, 60'000);
  EXPECT_EQ(r.telemetry.sent[5].period_error_ns, 0);
}

// realtime.spin_us (default min(20 µs, T_s/4)): the loop sleeps to d_j − 20 µs, then spins to d_j
// (a test clock's spin is a sleep, recorded too); the wake-up and the stamps stay the deadline's.
TEST(PlantRealtimeDriver, SleepsToSpinBeforeEachDeadlineThenSpinsToIt) {
  RealtimeRig r({"duration=0.001"});
  ASSERT_EQ(r.driver.run(), 0);
  ASSERT_GE(r.clock.sleeps.size(), 20u);
  for (std::size_t j = 0; j < 10; ++j) {
    EXPECT_EQ(r.clock.sleeps[2 * j], r.deadline(static_cast<std::int64_t>(j)) - 20'000) << j;
    EXPECT_EQ(r.clock.sleeps[2 * j + 1], r.deadline(static_cast<std::int64_t>(j))) << j;
  }
  ASSERT_EQ(r.states.sent.size(), 10u);
  EXPECT_EQ(r.states.sent[4].stamp_ns, r.deadline(4));
  EXPECT_EQ(r.telemetry.sent[5].period_error_ns, 0);
}

TEST(PlantRealtimeDriver, ACommandTakesEffectAtItsArrivalPlusTheInjectedDelay) {
  {
    RealtimeRig r({"duration=0.001"});  // no injected delay: effective at arrival, d_k + 30 µs
    ASSERT_EQ(r.driver.run(), 0);
    EXPECT_EQ(r.telemetry.sent[4].command_latency_ns, 30'000);
    EXPECT_EQ(r.engine.stats().deadline_misses, 0);
  }
  RealtimeRig r({"duration=0.001", "network.command_delay.samples=2"});
  ASSERT_EQ(r.driver.run(), 0);
  // The answer to state k arrives at d_k + 30 µs and takes effect 2·T_s later, in interval k+2:
  // its latency (state stamp → effective) is 230 µs, and it is no deadline miss.
  for (std::size_t k = 2; k < 10; ++k) EXPECT_EQ(r.telemetry.sent[k].command_latency_ns, 230'000) << k;
  EXPECT_EQ(r.telemetry.sent[1].command_latency_ns, -1);  // nothing was due yet
  EXPECT_EQ(r.engine.stats().deadline_misses, 0);
  EXPECT_EQ(r.engine.stats().commands_applied, 8);  // the answers to states 8 and 9 come after the end
}

TEST(PlantRealtimeDriver, TheTelemetryOfSampleJMinusOneLeavesAfterStateJ) {
  RealtimeRig r({"duration=0.0005"});  // 5 samples
  ASSERT_EQ(r.driver.run(), 0);
  const std::vector<std::string> expected{"state 0",     "state 1", "telemetry 0", "state 2", "telemetry 1",
                                          "state 3",     "telemetry 2", "state 4", "telemetry 3", "telemetry 4"};
  EXPECT_EQ(r.trace, expected);
  EXPECT_EQ(r.progress.ks, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
}

TEST(PlantRealtimeDriver, CommandsFromOutsideTheSessionAreNotApplied) {
  RealtimeRig r({"duration=0.001"});
  r.states.then = [&](const StateMsg& st) {
    r.inbox.add({kAxis, st.k, 5.0, st.stamp_ns, 0}, st.stamp_ns + 10'000, test::kStranger);
  };
  ASSERT_EQ(r.driver.run(), 0);
  EXPECT_EQ(r.engine.stats().commands_applied, 0);
  EXPECT_EQ(r.engine.stats().rejected.of(Rejection::foreign), 10);  // each in its own interval
  EXPECT_EQ(r.engine.stats().deadline_misses, 10);
}
