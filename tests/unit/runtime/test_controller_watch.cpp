// ControllerWatch (core/runtime/controller_watch.hpp): each change of the controllers' presence
// is one event; a takeover only once the first controller's run of commands has settled.
#include <gtest/gtest.h>

#include <sstream>

#include "core/runtime/controller_watch.hpp"
#include "tests/unit/runtime/driver_fakes.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;

namespace {
struct WatchRig {
  Scenario s = test::paper_scenario("fig6_regulation.yaml");
  test::FakeClock clock;
  test::Recorder<StateMsg> states;
  test::Recorder<TelemetryRecord> telemetry;
  test::FakePeers peers;
  test::Progress progress;
  test::EventLog events;
  std::ostringstream log;
  PlantEngine engine{s, events, true};
  PlantPorts ports{clock, states, telemetry, peers, progress, events, log};
  ControllerWatch watch{engine, ports};
};
}  // namespace

TEST(ControllerWatch, AnnouncesEachPresenceChangeOnce) {
  WatchRig r;
  bool alive = true;
  r.peers.alive = [&] { return alive; };
  EXPECT_TRUE(r.watch.alive());
  EXPECT_TRUE(r.events.events.empty());
  alive = false;
  EXPECT_FALSE(r.watch.alive());
  EXPECT_FALSE(r.watch.alive());
  alive = true;
  EXPECT_TRUE(r.watch.alive());
  EXPECT_TRUE(r.watch.alive());
  ASSERT_EQ(r.events.events.size(), 2u);
  EXPECT_EQ(r.events.events[0].first, "peer_lost");
  EXPECT_EQ(r.events.events[1].first, "peer_back");
  EXPECT_EQ(r.log.str(), "doblab-plant: controller lost (DDS lease expired) at t=0 s\n"
                         "doblab-plant: controller back at t=0 s\n");
}

TEST(ControllerWatch, ATakeoverNeedsTenCommandsInARowFromTheFormerController) {
  WatchRig r;
  for (int i = 0; i < 9; ++i) r.watch.applied_from(test::kMember);
  r.watch.applied_from(test::kOther);  // after 9: still settling
  EXPECT_EQ(r.events.count("takeover"), 0);
  for (int i = 0; i < 9; ++i) r.watch.applied_from(test::kOther);  // 10 in a row
  r.watch.applied_from(test::kMember);
  EXPECT_EQ(r.events.count("takeover"), 1);
  EXPECT_NE(r.log.str().find("takeover: another controller's commands from t=0 s"), std::string::npos);
}
