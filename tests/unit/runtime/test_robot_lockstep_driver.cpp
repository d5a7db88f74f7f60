// RobotLockstepDriver (core/runtime/robot_lockstep_driver.hpp) on in-process ports: every joint's
// state goes out with its axis, the sample waits for every joint's command (a late joint is
// resent alone, with the backoff of one axis), a command naming an axis outside the robot is
// rejected by joint 0, and the telemetry of each joint equals simulate_robot's bit for bit.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "core/runtime/controller_engine.hpp"
#include "core/runtime/robot_lockstep_driver.hpp"
#include "core/runtime/robot_simulator.hpp"
#include "core/scenario/config.hpp"
#include "tests/unit/runtime/driver_fakes.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;

namespace {

struct NoFaults : FaultGate {
  bool hold_at(std::int64_t) override { return true; }
};

// The arm of tests/unit/configs/arm_short.yaml (30 samples, a payload change at 12); a fake controller process per joint (the real
// engine) answers each new state after reply_ns(axis, k) of fake time.
struct Rig {
  Rig()
      : s(load_scenario(test::fixture("arm_short.yaml"))),
        robot(s, {&events, &events}, true) {
    for (std::uint32_t i = 0; i < 2; ++i) controllers.push_back(std::make_unique<ControllerEngine>(robot.scenario(i), events, i));
    states.then = [this](const StateMsg& st) {
      if (!answered.insert({st.axis, st.k}).second) return;
      const ControllerReply r = controllers.at(st.axis)->on_state(st, true, 0, [] { return std::int64_t{0}; });
      inbox.add(r.command, clock.now + reply_ns(st.axis, st.k));
      if (st.k == 0 && st.axis == 0) inbox.add({5, 0, 99.0, st.stamp_ns, 0}, clock.now);  // no joint 5
    };
    for (auto& t : telemetry) ports.telemetry.push_back(&t);
  }
  int sent(std::uint32_t axis, std::int64_t k) const {
    return static_cast<int>(std::count_if(states.sent.begin(), states.sent.end(),
                                          [&](const StateMsg& m) { return m.axis == axis && m.k == k; }));
  }

  Scenario s;
  test::FakeClock clock;
  test::ScheduledInbox<CommandMsg> inbox{clock};
  test::Recorder<StateMsg> states;
  std::array<test::Recorder<TelemetryRecord>, 2> telemetry;
  test::FakePeers peers;
  test::Progress progress;
  test::EventLog events;
  NoFaults gate;
  std::ostringstream log;
  std::set<std::pair<std::uint32_t, std::int64_t>> answered;
  std::function<std::int64_t(std::uint32_t, std::int64_t)> reply_ns = [](std::uint32_t, std::int64_t) { return 10'000; };
  RobotPlant robot;
  std::vector<std::unique_ptr<ControllerEngine>> controllers;
  RobotPlantPorts ports{clock, states, {}, peers, progress, events, log};
  RobotLockstepDriver driver{s, robot, ports, inbox, gate};
};

}  // namespace

TEST(RobotLockstepDriver, EveryJointIsAwaitedAndEqualsSimulateBitForBit) {
  Rig r;
  r.reply_ns = [](std::uint32_t axis, std::int64_t k) { return axis == 1 && k == 3 ? 30'000'000 : 10'000; };  // joint 1 at k=3: 30 ms
  ASSERT_EQ(r.driver.run(), 0);
  // Joint 1's state 3 is resent after the 2, 4 and 8 ms timeouts (14 ms); the 16 ms wait sees its
  // answer at 30 ms. Joint 0's, answered at once, is not resent.
  EXPECT_EQ(r.sent(0, 3), 1);
  EXPECT_EQ(r.sent(1, 3), 4);
  EXPECT_EQ(r.driver.states_resent(), 3);
  // One wait per sample (both answers arrive together); at k = 3 also the 3 timeouts and the wait
  // that sees the late answer.
  EXPECT_EQ(r.inbox.waits.size(), 30u + 4u);
  EXPECT_EQ(r.robot.joint(0).stats().rejected.of(Rejection::wrong_axis), 1);  // the command for joint 5
  std::map<std::size_t, std::vector<PlantRecord>> sim;
  simulate_robot(r.s, [&](std::size_t axis, const SampleRecord& rec) { sim[axis].push_back(rec.plant); });
  for (std::size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(r.telemetry[i].sent.size(), 30u) << i;
    ASSERT_EQ(sim[i].size(), 30u) << i;
    for (std::size_t k = 0; k < 30; ++k) {
      const PlantRecord& a = r.telemetry[i].sent[k].plant;
      const PlantRecord& b = sim[i][k];
      ASSERT_EQ(a.k, static_cast<std::int64_t>(k));
      EXPECT_EQ(a.q, b.q) << "axis " << i << " k " << k;
      EXPECT_EQ(a.qdot, b.qdot) << "axis " << i << " k " << k;
      EXPECT_EQ(a.current_applied, b.current_applied) << "axis " << i << " k " << k;
      EXPECT_EQ(a.tau_dis, b.tau_dis) << "axis " << i << " k " << k;
    }
    EXPECT_EQ(r.robot.joint(i).stats().commands_applied, 30) << i;
    EXPECT_TRUE(r.robot.joint(i).deterministic()) << i;
  }
  EXPECT_NE(r.telemetry[0].sent[29].plant.q, r.telemetry[1].sent[29].plant.q);  // two joints, two trajectories
}

TEST(RobotLockstepDriver, NoControllerAliveGivesUpOnEveryAwaitingJoint) {
  Rig r;
  r.peers.alive = [&r] { return r.robot.k() < 10; };  // the controllers are gone from sample 10
  ASSERT_EQ(r.driver.run(), 0);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(r.robot.joint(i).stats().given_up, 20) << i;
    EXPECT_FALSE(r.robot.joint(i).deterministic()) << i;
  }
  EXPECT_EQ(r.events.count("peer_lost"), 1);
}
