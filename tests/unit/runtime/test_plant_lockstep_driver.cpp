// PlantLockstepDriver (core/runtime/plant_lockstep_driver.hpp) on in-process ports: no give-up
// on a slow live controller, resends at 2, 4, 8 … 50 ms, peer-lost pacing and recovery, the
// fault gate.
#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "core/runtime/plant_lockstep_driver.hpp"
#include "tests/unit/runtime/driver_fakes.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;
using doblab::test::kMember;

namespace {

struct Gate : FaultGate {
  std::int64_t fail_at = -1;
  bool hold_at(std::int64_t k) override { return k != fail_at; }
};

// A plant driven by a fake controller that answers each new state (not resends) after
// reply_ns(k) of fake time, with I = 0.1·(k+1), while `peers` say it is alive.
struct Rig {
  explicit Rig(std::vector<std::string> overrides) : s(test::paper_scenario("fig6_regulation.yaml", overrides)) {
    states.then = [this](const StateMsg& st) {
      if (!answered.insert(st.k).second || !peers.any_alive()) return;
      inbox.add({kAxis, st.k, 0.1 * static_cast<double>(st.k + 1), st.stamp_ns, clock.now}, clock.now + reply_ns(st.k));
    };
  }
  int run() { return driver.run(); }
  int published(std::int64_t k) const {
    return static_cast<int>(std::count_if(states.sent.begin(), states.sent.end(), [k](const StateMsg& m) { return m.k == k; }));
  }

  Scenario s;
  test::FakeClock clock;
  test::ScheduledInbox<CommandMsg> inbox{clock};
  test::Recorder<StateMsg> states;
  test::Recorder<TelemetryRecord> telemetry;
  test::FakePeers peers;
  test::Progress progress;
  test::EventLog events;
  Gate gate;
  std::ostringstream log;
  std::set<std::int64_t> answered;
  std::function<std::int64_t(std::int64_t)> reply_ns = [](std::int64_t) { return 10'000; };
  PlantEngine engine{s, events, true};
  PlantPorts ports{clock, states, telemetry, peers, progress, events, log};
  PlantLockstepDriver driver{s, engine, ports, inbox, gate};
};

const std::vector<std::int64_t> kBackoffMs{2, 4, 8, 16, 32, 50, 50, 50, 50, 50};

}  // namespace

TEST(PlantLockstepDriver, WaitsForALateCommandAndResendsWithExponentialBackoff) {
  Rig r({"duration=0.001"});  // 10 samples
  r.reply_ns = [](std::int64_t k) { return k == 2 ? 300'000'000 : 10'000; };  // state 2: 300 ms
  ASSERT_EQ(r.run(), 0);
  // Samples 0, 1: one wait each; sample 2: timeouts after 2+4+8+16+32+4·50 = 262 ms, the 10th
  // wait (50 ms) sees the answer at 300 ms; then one wait per sample again.
  ASSERT_EQ(r.inbox.waits.size(), 9u + 10u);
  for (std::size_t i = 0; i < kBackoffMs.size(); ++i) EXPECT_EQ(r.inbox.waits[2 + i], kBackoffMs[i] * 1'000'000) << i;
  EXPECT_EQ(r.driver.states_resent(), 9);  // one after each of the 9 timeouts
  EXPECT_EQ(r.published(2), 10);
  for (const StateMsg& m : r.states.sent) {
    if (m.k == 2) {
      EXPECT_EQ(m.stamp_ns, r.states.sent[2].stamp_ns);  // the same state again
    }
  }
  // Nothing given up: every command applied, the run stays deterministic.
  EXPECT_EQ(r.engine.stats().commands_applied, 10);
  EXPECT_EQ(r.engine.stats().given_up, 0);
  EXPECT_TRUE(r.engine.deterministic());
  ASSERT_EQ(r.telemetry.sent.size(), 10u);
  EXPECT_DOUBLE_EQ(r.telemetry.sent[3].plant.current_applied, 0.3);  // the late answer to state 2 holds in 3
  EXPECT_EQ(r.progress.ks.front(), 0);
  EXPECT_EQ(r.progress.ks.back(), 9);
}

TEST(PlantLockstepDriver, ReliableQosWaitsTheSameButNeverResends) {
  Rig r({"duration=0.001", "network.lockstep_qos=reliable"});
  r.reply_ns = [](std::int64_t k) { return k == 2 ? 300'000'000 : 10'000; };
  ASSERT_EQ(r.run(), 0);
  EXPECT_EQ(r.inbox.waits.size(), 19u);
  EXPECT_EQ(r.driver.states_resent(), 0);
  EXPECT_EQ(r.published(2), 1);
  EXPECT_EQ(r.engine.stats().commands_applied, 10);
}

TEST(PlantLockstepDriver, APeerLostIsPacedAtOneMillisecondAndRecovers) {
  Rig r({"duration=0.003"});  // 30 samples, T_s = 0.1 ms: pace max(T_s, 1 ms) = 1 ms
  std::int64_t lost_from = -1;
  r.peers.alive = [&] { return lost_from < 0 || r.clock.now < lost_from || r.clock.now >= lost_from + 10'000'000; };
  const auto answer = r.states.then;
  r.states.then = [&](const StateMsg& st) {
    if (st.k == 5 && lost_from < 0) lost_from = r.clock.now;  // the controller is lost for 10 ms
    answer(st);
  };
  ASSERT_EQ(r.run(), 0);
  // Samples 5 … 14 are given up, one 1 ms pace each; 15 finds the controller back.
  EXPECT_EQ(r.engine.stats().given_up, 10);
  ASSERT_EQ(r.clock.sleeps.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(r.clock.sleeps[i], lost_from + static_cast<std::int64_t>(i + 1) * 1'000'000);
  EXPECT_EQ(r.events.count("peer_lost"), 1);
  EXPECT_EQ(r.events.first_k("peer_lost"), 5);
  EXPECT_EQ(r.events.count("peer_back"), 1);
  EXPECT_EQ(r.events.first_k("peer_back"), 15);
  EXPECT_EQ(r.engine.stats().commands_applied, 20);
  EXPECT_FALSE(r.engine.deterministic());
  EXPECT_NE(r.log.str().find("controller lost (DDS lease expired)"), std::string::npos);
  EXPECT_EQ(r.telemetry.sent.size(), 30u);
}

TEST(PlantLockstepDriver, PeerLostPaceIsTheSampleTimeWhenThatIsLonger) {
  Rig r({"duration=0.02", "sample_time=2.0e-3"});  // 10 samples of 2 ms
  r.peers.alive = [] { return false; };
  ASSERT_EQ(r.run(), 0);
  ASSERT_EQ(r.clock.sleeps.size(), 10u);
  for (std::size_t i = 1; i < 10; ++i) EXPECT_EQ(r.clock.sleeps[i] - r.clock.sleeps[i - 1], 2'000'000);
  EXPECT_EQ(r.engine.stats().given_up, 10);
}

TEST(PlantLockstepDriver, ALauncherGoneDuringAFaultStopsTheRunWithFour) {
  Rig r({"duration=0.001"});
  r.gate.fail_at = 4;
  EXPECT_EQ(r.run(), 4);
  EXPECT_EQ(r.telemetry.sent.size(), 4u);  // samples 0 … 3, then no state 4
  EXPECT_EQ(r.published(4), 0);
  EXPECT_EQ(r.events.first_k("error"), 4);
}

TEST(PlantLockstepDriver, AStopRequestEndsWith130AfterTheCurrentSample) {
  Rig r({"duration=0.001"});
  r.clock.stop = [&] { return r.telemetry.sent.size() >= 3; };
  EXPECT_EQ(r.run(), 130);
  EXPECT_EQ(r.telemetry.sent.size(), 3u);
}

TEST(PlantLockstepDriver, CommandsFromOutsideTheSessionAreNotApplied) {
  Rig r({"duration=0.001", "network.lockstep_qos=reliable"});
  r.states.then = [&](const StateMsg& st) {
    if (!r.answered.insert(st.k).second) return;
    r.inbox.add({kAxis, st.k, 9.0, st.stamp_ns, 0}, r.clock.now + 1'000, test::kStranger);  // first: a stranger
    r.inbox.add({kAxis, st.k, 0.5, st.stamp_ns, 0}, r.clock.now + 2'000, kMember);
  };
  ASSERT_EQ(r.run(), 0);
  EXPECT_EQ(r.engine.stats().rejected.of(Rejection::foreign), 10);
  EXPECT_EQ(r.engine.stats().commands_applied, 10);
  EXPECT_DOUBLE_EQ(r.telemetry.sent[5].plant.current_applied, 0.5);
}

// The answer to state k is taken in within sample k whatever the model's delay: a 25-sample
// command delay window (longer than the 20-sample watchdog) with answers 10 µs after each state.
// Taking in only the command due in the interval left the early answers to arrival order, and
// the watchdog tripped where `simulate` (which takes each answer in at its k) does not.
TEST(PlantLockstepDriver, ADelayedAnswerIsTakenInWithinItsOwnSample) {
  Rig r({"duration=0.01", "faults=[{kind: delay, path: command, from: 0.002, to: 0.006, samples: 25}]"});
  ASSERT_EQ(r.run(), 0);
  EXPECT_EQ(r.engine.watchdog().trips(), 0);
  EXPECT_EQ(r.engine.stats().commands_applied, 100);
  EXPECT_EQ(r.inbox.waits.size(), 100u);  // one wait per sample, the window's samples too
  ASSERT_EQ(r.telemetry.sent.size(), 100u);
  // I = 0.1·(k+1): command 19 (no delay) holds until command 20 takes effect in interval 45;
  // at the window's end (k 60) command 35 (due 60) and command 60 (no delay) meet: 60 wins.
  EXPECT_DOUBLE_EQ(r.telemetry.sent[45].plant.current_applied, 0.1 * 20);
  EXPECT_DOUBLE_EQ(r.telemetry.sent[46].plant.current_applied, 0.1 * 21);
  EXPECT_DOUBLE_EQ(r.telemetry.sent[61].plant.current_applied, 0.1 * 61);
  EXPECT_TRUE(r.engine.deterministic());
}

// A command-path partition: the model loses every answer, yet each one is awaited in its sample,
// so the controller has stepped state k before state k+1 goes out (as in `simulate`); without
// the wait the plant published states back to back and a best-effort controller missed some.
TEST(PlantLockstepDriver, AnAnswerTheModelLosesIsStillAwaitedInItsSample) {
  Rig r({"duration=0.01", "faults=[{kind: loss, path: command, from: 0.002, to: 0.006, rate: 1}]"});
  std::vector<std::size_t> unanswered;  // per published state: answers still on their way
  const auto answer = r.states.then;
  r.states.then = [&](const StateMsg& st) {
    unanswered.push_back(r.inbox.queue.size());
    answer(st);
  };
  ASSERT_EQ(r.run(), 0);
  ASSERT_EQ(unanswered.size(), 100u);
  for (std::size_t k = 0; k < 100; ++k) EXPECT_EQ(unanswered[k], 0u) << k;
  EXPECT_EQ(r.engine.stats().commands_lost_by_model, 40);
  EXPECT_EQ(r.engine.stats().commands_applied, 60);
  EXPECT_EQ(r.engine.watchdog().trips(), 1);  // 40 samples without a command > 20
  EXPECT_EQ(r.engine.stats().rejected.total(), 0);
}
