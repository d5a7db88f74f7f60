// MonitorDriver (core/runtime/monitor_driver.hpp) on in-process ports with a fake clock: the
// records reach the engine with their writer's trust, and each way a run's recording ends.
#include <gtest/gtest.h>

#include <sstream>

#include "core/runtime/monitor_driver.hpp"
#include "tests/unit/runtime/driver_fakes.hpp"

using namespace doblab;
using namespace doblab::runtime;
using nlohmann::json;

namespace {

struct Ticks : MonitorTicks {
  int passes = 0, status = 0;
  void pass() override { ++passes; }
  void status_tick() override { ++status; }
};

struct Rows : RowSink {
  std::vector<std::int64_t> ks;
  void row(const JoinedSample& s) override { ks.push_back(s.row.k); }
  void event(const json&) override {}
};

constexpr std::int64_t kMs = 1'000'000;
const WriterId kPlant{3}, kController{4};

struct Rig {
  Rig() {
    s.duration = 0.001;  // 10 samples of 0.1 ms
    clock.now = 1'000 * kMs;
    t0 = clock.now;
    plants.members = {kPlant};
    controllers.members = {kController};
    launchers.members = {};
  }
  // Samples [from, to) of both halves, arriving at t0 + at_ms (from strangers if `foreign`).
  void batch(std::int64_t from, std::int64_t to, std::int64_t at_ms, bool foreign = false) {
    RecordBatch<TelemetryRecord> p;
    RecordBatch<ControllerRecord> c;
    for (std::int64_t k = from; k < to; ++k) {
      TelemetryRecord r;
      r.plant.k = k;
      r.plant.t = 1e-4 * static_cast<double>(k);
      p.records.push_back(r);
      ControllerRecord cr;
      cr.k = k;
      c.records.push_back(cr);
    }
    telemetry.add(p, t0 + at_ms * kMs, foreign ? test::kStranger : kPlant);
    status.add(c, t0 + at_ms * kMs, foreign ? test::kStranger : kController);
  }
  void end(const std::string& source, std::int64_t at_ms, const json& detail) {
    events.add({1000, at_ms, source, "end", detail.dump()}, t0 + at_ms * kMs, source == "plant" ? kPlant : kController);
  }
  int run() { return MonitorDriver(engine, ports).run(); }

  Scenario s;
  std::int64_t t0 = 0;
  test::FakeClock clock;
  test::ScheduledInbox<RecordBatch<TelemetryRecord>> telemetry{clock};
  test::ScheduledInbox<RecordBatch<ControllerRecord>> status{clock};
  test::ScheduledInbox<EventRecord> events{clock};
  test::FakePeers plants, controllers, launchers;
  Ticks ticks;
  std::ostringstream log;
  Rows rows;
  MonitorEngine engine{s, "1", "d", rows};
  MonitorPorts ports{clock, telemetry, status, events, plants, controllers, launchers, ticks, log};
};

}  // namespace

TEST(MonitorDriver, RecordsTheRunAndEndsOnceBothEndRecordsCame) {
  Rig r;
  r.batch(0, 5, 10);
  r.batch(5, 10, 30);
  r.end("plant", 50, {{"samples", 10}});
  r.end("controller", 70, {{"steps", 10}});
  EXPECT_EQ(r.run(), 0);
  EXPECT_EQ(r.rows.ks, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_TRUE(r.engine.controller_ended());
  // Waits: to 10 ms and 30 ms (telemetry), then 20 ms passes: 50 (plant end), 70 (controller end).
  EXPECT_EQ(r.clock.now - r.t0, 70 * kMs);
  EXPECT_EQ(r.ticks.passes, 4);
  EXPECT_EQ(r.ticks.status, 1);  // the first pass; the next one would be 500 ms later
  EXPECT_NE(r.log.str().find("[monitor] t=0.000 s  k=4"), std::string::npos);
}

TEST(MonitorDriver, RecordsOfWritersOutsideTheSessionAreForeign) {
  Rig r;
  r.batch(0, 10, 10, true);
  r.batch(0, 10, 20);
  r.events.add({3, 1, "plant", "watchdog_trip", "{}"}, r.t0 + 15 * kMs, test::kStranger);
  r.end("plant", 30, {{"samples", 10}});
  r.end("controller", 30, {{"steps", 10}});
  EXPECT_EQ(r.run(), 0);
  EXPECT_EQ(r.engine.foreign(), 3);  // two batches and the event
  EXPECT_EQ(r.rows.ks.size(), 10u);
  EXPECT_EQ(r.log.str().find("watchdog_trip"), std::string::npos);  // not a new event of the run
}

TEST(MonitorDriver, WaitsFiveSecondsForTheControllerAfterThePlantsEnd) {
  Rig r;
  r.batch(0, 10, 10);
  r.end("plant", 20, {{"samples", 10}});
  EXPECT_EQ(r.run(), 0);
  EXPECT_FALSE(r.engine.controller_ended());
  EXPECT_EQ(r.clock.now - r.t0, (30 + 5020) * kMs);  // seen at the 30 ms pass; the first pass > 5 s later
}

TEST(MonitorDriver, GivesUpAfterThirtySecondsWithoutARow) {
  Rig r;
  EXPECT_EQ(r.run(), 1);
  EXPECT_EQ(r.clock.now - r.t0, 30'040 * kMs);  // silent since the first pass (20 ms)
  EXPECT_NE(r.log.str().find("no telemetry for 30 s and no end of run: giving up"), std::string::npos);
}

TEST(MonitorDriver, AStopWaitsTwoSecondsForThePlantsEnd) {
  Rig r;
  r.batch(0, 5, 10);
  r.clock.stop = [&] { return r.clock.now - r.t0 >= 100 * kMs; };
  EXPECT_EQ(r.run(), 1);  // the plant's end never came
  EXPECT_EQ(r.clock.now - r.t0, (110 + 2020) * kMs);  // asked at the 110 ms pass
  Rig q;
  q.batch(0, 5, 10);
  q.end("plant", 300, {{"samples", 5}});
  q.clock.stop = [&] { return q.clock.now - q.t0 >= 100 * kMs; };
  EXPECT_EQ(q.run(), 0);
  EXPECT_EQ(q.clock.now - q.t0, 310 * kMs);  // the first pass after the end
}
