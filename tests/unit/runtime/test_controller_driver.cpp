// ControllerDriver (core/runtime/controller_driver.hpp) on in-process ports: the direct path
// (answers, idempotent resends, foreign states), the delayed path (released at arrival + the
// injected delay, in order), the plant gone for more than 5 s, a stop.
#include <gtest/gtest.h>

#include <sstream>

#include "core/runtime/controller_driver.hpp"
#include "tests/unit/runtime/driver_fakes.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;
using test::kMember;

namespace {

struct FakePlant : PlantSignals {
  explicit FakePlant(test::FakeClock& c) : clock(c) {}
  bool ended() override { return clock.now >= end_ns; }
  void wait(std::int64_t timeout_ns) override {
    ++waits;
    clock.now += timeout_ns;
  }
  test::FakeClock& clock;
  std::int64_t end_ns = INT64_MAX;
  int waits = 0;
};

struct Rig {
  explicit Rig(std::vector<std::string> overrides) : s(test::paper_scenario("fig6_regulation.yaml", overrides)) {
    clock.now = 1'000'000'000;
  }
  Scenario s;
  test::FakeClock clock;
  test::Recorder<CommandMsg> commands;
  test::Recorder<ControllerRecord> status;
  test::Recorder<ControllerCheckpoint> checkpoints;
  test::FakePeers plants;
  FakePlant plant{clock};
  test::ScheduledInbox<StateMsg> inbox{clock};
  std::ostringstream log;
  test::EventLog events;
  ControllerEngine engine{s, events};
  ControllerPorts ports{clock, commands, status, &checkpoints, plants, plant, inbox, log};
  ControllerDriver driver{s, engine, ports};
};

StateMsg state(std::int64_t k, double q) { return {kAxis, k, 1e-4 * static_cast<double>(k), q, 0.01 * q, 7 + k}; }

}  // namespace

TEST(ControllerDriver, DirectPathAnswersNewStatesAndResendsTheSameCommand) {
  Rig r({});
  ASSERT_FALSE(r.driver.delayed());
  // What the engine alone answers, for comparison.
  test::EventLog ev2;
  ControllerEngine reference(r.s, ev2);
  const auto now = [&] { return r.clock.now; };
  const double i0 = reference.on_state(state(0, 0.001), true, 0, now).command.current;
  const double i1 = reference.on_state(state(1, 0.002), true, 0, now).command.current;

  r.driver.on_state(state(0, 0.001), kMember, 100);
  r.driver.on_state(state(0, 0.001), kMember, 200);  // a resend: the same command again
  r.driver.on_state(state(1, 0.002), test::kStranger, 300);
  r.driver.on_state(state(1, 0.002), kMember, 400);
  ASSERT_EQ(r.commands.sent.size(), 3u);
  EXPECT_EQ(r.commands.sent[0].current, i0);
  EXPECT_EQ(r.commands.sent[1].current, i0);
  EXPECT_EQ(r.commands.sent[1].stamp_ns, r.commands.sent[0].stamp_ns);
  EXPECT_EQ(r.commands.sent[0].state_stamp_ns, 7);
  EXPECT_EQ(r.commands.sent[2].k, 1);
  EXPECT_EQ(r.commands.sent[2].current, i1);
  // Status and checkpoints only for the two fresh answers.
  ASSERT_EQ(r.status.sent.size(), 2u);
  EXPECT_EQ(r.status.sent[1].k, 1);
  ASSERT_EQ(r.checkpoints.sent.size(), 2u);
  EXPECT_EQ(r.checkpoints.sent[1].k, 1);
  EXPECT_EQ(r.engine.end_record()["states_received"], 4);
}

TEST(ControllerDriver, DelayedPathReleasesEachStateAtItsArrivalPlusTheDelay) {
  Rig r({"mode=realtime", "network.state_delay.samples=1"});  // 1·T_s = 100 µs
  ASSERT_TRUE(r.driver.delayed());
  const std::int64_t t0 = r.clock.now;
  // Two states arrived before the loop starts, three while it sleeps to the first releases; the
  // last one is taken at the 200 µs poll after an empty line (t0 + 370 µs), 10 µs before its release.
  const std::vector<std::int64_t> arrival{t0 - 50'000, t0 - 20'000, t0 + 10'000, t0 + 40'000, t0 + 70'000, t0 + 280'000};
  for (int k = 0; k < 6; ++k) r.inbox.add(state(k, 0.001 * (k + 1)), arrival[k]);
  r.plant.end_ns = t0 + 5'000'000;
  ASSERT_EQ(r.driver.run(), 0);
  ASSERT_EQ(r.commands.sent.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(r.commands.sent[k].k, k);
    EXPECT_EQ(r.commands.sent[k].stamp_ns, arrival[k] + 100'000) << k;  // computed at its release
  }
  EXPECT_EQ(r.plant.waits, 0);  // the delayed path sleeps on the delay line, not on the plant's events
}

TEST(ControllerDriver, ThePlantGoneForMoreThanFiveSecondsEndsWithOne) {
  Rig r({});
  const std::int64_t t0 = r.clock.now;
  r.plants.alive = [] { return false; };
  EXPECT_EQ(r.driver.run(), 1);
  // Lost from the first 20 ms pass on; the first pass more than 5 s later ends it.
  EXPECT_EQ(r.plant.waits, 252);
  EXPECT_EQ(r.clock.now - t0, 252 * 20'000'000LL);
  EXPECT_NE(r.log.str().find("the session's plant is gone (DDS lease expired) for 5.02 s"), std::string::npos);
}

TEST(ControllerDriver, APlantBackWithinFiveSecondsIsNoErrorAndAStopEndsWith130) {
  Rig r({});
  const std::int64_t t0 = r.clock.now;
  r.plants.alive = [&] { return r.clock.now - t0 > 4'000'000'000LL; };
  r.clock.stop = [&] { return r.clock.now - t0 >= 9'000'000'000LL; };
  EXPECT_EQ(r.driver.run(), 130);
  EXPECT_EQ(r.plant.waits, 450);
}
