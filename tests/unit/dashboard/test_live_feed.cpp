#include <gtest/gtest.h>

#include "core/runtime/monitor_engine.hpp"
#include "dashboard/live_feed.hpp"
#include "tests/unit/dashboard/dashboard_sse_parse.hpp"

using namespace doblab::dashboard;
using doblab::test::take_sse;

namespace {

// The row MonitorEngine's join releases for plant sample k and controller sample k.
doblab::runtime::JoinedSample joined(std::int64_t k, double ts = 1e-4) {
  doblab::runtime::JoinedSample j;
  j.row.k = k;
  j.row.t = static_cast<double>(k) * ts;
  j.row.q = 0.001 * static_cast<double>(k);
  j.row.current_applied = 2.0 * static_cast<double>(k);
  j.row.tau_dis = 0.1;
  j.command_latency_ns = (k % 100 + 1) * 1000;
  j.has_controller = true;
  j.row.q_ref = 1.0 + static_cast<double>(k);
  j.row.current = -static_cast<double>(k);
  j.row.tau_dis_hat = 0.5 * static_cast<double>(k);
  return j;
}

// All "samples" messages a client has queued, concatenated column by column.
struct Received {
  std::vector<std::int64_t> k, misses;
  std::vector<double> q, q_ref, current, current_applied;
  std::vector<std::string> events;
  std::vector<nlohmann::json> stats;
  bool ended = false;
};

void collect(FeedClient& c, Received& r) {
  std::string buf, chunk;
  while (c.next(chunk, std::chrono::milliseconds(0)) && !chunk.empty()) buf += chunk;
  for (auto& m : take_sse(buf)) {
    if (m.event == "samples") {
      for (std::size_t i = 0; i < m.data["k"].size(); ++i) {
        r.k.push_back(m.data["k"][i]);
        r.misses.push_back(m.data["misses"][i]);
        r.q.push_back(m.data["q"][i]);
        r.q_ref.push_back(m.data["q_ref"][i].is_null() ? -999.0 : m.data["q_ref"][i].get<double>());
        r.current.push_back(m.data["current"][i].is_null() ? -999.0 : m.data["current"][i].get<double>());
        r.current_applied.push_back(m.data["current_applied"][i]);
      }
    } else if (m.event == "event") {
      r.events.push_back(m.data["kind"]);
    } else if (m.event == "stats") {
      r.stats.push_back(m.data);
    } else if (m.event == "end") {
      r.ended = true;
    }
  }
}

}  // namespace

TEST(DashboardLiveFeed, SendsTheJoinedRowsAsTheyCame) {
  LiveFeed feed;
  auto client = feed.subscribe();
  ASSERT_TRUE(client);
  for (std::int64_t k = 0; k < 10; ++k) feed.push(joined(k));
  feed.process(0.0);
  Received r;
  collect(*client, r);
  ASSERT_EQ(r.k.size(), 10u);  // within the burst budget: every sample
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(r.k[i], static_cast<std::int64_t>(i));
    EXPECT_DOUBLE_EQ(r.q[i], 0.001 * static_cast<double>(i));
    EXPECT_DOUBLE_EQ(r.q_ref[i], 1.0 + static_cast<double>(i));
    EXPECT_DOUBLE_EQ(r.current[i], -static_cast<double>(i));
    EXPECT_DOUBLE_EQ(r.current_applied[i], 2.0 * static_cast<double>(i));
  }
}

TEST(DashboardLiveFeed, ResentSamplesAreDroppedSoTheStreamStaysMonotonic) {
  LiveFeed feed;
  auto client = feed.subscribe();
  for (std::int64_t k : {0, 1, 2, 1, 2, 3}) feed.push(joined(k));  // never from the engine; still guarded
  feed.process(0.0);
  Received r;
  collect(*client, r);
  EXPECT_EQ(r.k, (std::vector<std::int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(feed.stats().samples_joined, 4);
}

TEST(DashboardLiveFeed, RowsFromTheEngineJoinCarryItsHeldValues) {
  // The page shows what trajectory.csv holds: the engine's join (not a second one) decides.
  doblab::Scenario sc;
  sc.duration = 1.0;
  struct Null : doblab::runtime::RowSink {
    LiveFeed* feed = nullptr;
    void row(const doblab::runtime::JoinedSample& j) override { feed->push(j); }
    void event(const nlohmann::json&) override {}
  } sink;
  LiveFeed feed;
  sink.feed = &feed;
  doblab::runtime::MonitorEngine engine(sc, "1", "d", sink);
  auto client = feed.subscribe();
  doblab::runtime::TelemetryRecord p0, p1, p2;
  p0.plant.k = 0, p1.plant.k = 1, p2.plant.k = 2;
  p0.plant.q = 0.5, p1.plant.q = 0.6, p2.plant.q = 0.7;
  doblab::runtime::ControllerRecord c0, c2;
  c0.k = 0, c0.out.q_ref = 1.0;
  c2.k = 2, c2.out.q_ref = 3.0;
  engine.telemetry(0, {p0, p1, p2}, true);
  engine.controller_status(0, {c0}, true);
  engine.poll();  // k = 1 waits: its controller half may still come
  feed.process(0.0);
  Received r;
  collect(*client, r);
  ASSERT_EQ(r.k.size(), 1u);
  engine.controller_status(0, {c2}, true);  // the controller answered k = 2: k = 1 never will
  engine.poll();
  feed.process(0.1);
  collect(*client, r);
  ASSERT_EQ(r.k.size(), 3u);
  EXPECT_DOUBLE_EQ(r.q_ref[1], 1.0);  // controller(0) held, as trajectory.csv does
  EXPECT_DOUBLE_EQ(r.q_ref[2], 3.0);
  EXPECT_DOUBLE_EQ(r.q[2], 0.7);
}

TEST(DashboardLiveFeed, DecimationBoundsPointsPerSecondAndCountsEveryMiss) {
  FeedConfig c;
  c.max_points_per_second = 100.0;
  c.burst_points = 10.0;
  c.tick_s = 0.1;
  LiveFeed feed(c);
  auto client = feed.subscribe();
  Received r;
  std::int64_t k = 0, misses = 0;
  const double seconds = 10.0;
  const int ticks = static_cast<int>(seconds / c.tick_s);
  for (int tick = 1; tick <= ticks; ++tick) {
    for (int i = 0; i < 1000; ++i, ++k) {  // 10 kHz
      auto p = joined(k);
      if (k % 7 == 3) {
        p.plant_flags |= 1;
        ++misses;
      }
      feed.push(p);
    }
    feed.process(tick * c.tick_s);
    collect(*client, r);
  }
  feed.stop();  // sends the newest sample and "end"
  collect(*client, r);
  const double bound = c.burst_points + c.max_points_per_second * seconds + 1.0;
  EXPECT_LE(static_cast<double>(r.k.size()), bound);
  EXPECT_GE(static_cast<double>(r.k.size()), 0.9 * c.max_points_per_second * seconds);  // the budget is used
  ASSERT_FALSE(r.k.empty());
  EXPECT_EQ(r.k.back(), k - 1);                         // the page ends where the run did
  EXPECT_EQ(r.misses.back(), misses);                   // counted over every sample, not the sent ones
  for (std::size_t i = 1; i < r.k.size(); ++i) ASSERT_GT(r.k[i], r.k[i - 1]);
  for (std::size_t i = 0; i < r.k.size(); ++i) {        // each point is a real sample, joined by k
    ASSERT_DOUBLE_EQ(r.q[i], 0.001 * static_cast<double>(r.k[i]));
    ASSERT_DOUBLE_EQ(r.q_ref[i], 1.0 + static_cast<double>(r.k[i]));
  }
  EXPECT_TRUE(r.ended);
  ASSERT_FALSE(r.stats.empty());
  EXPECT_EQ(r.stats.back()["count"], k);                 // latency over every sample
  EXPECT_EQ(r.stats.back()["deadline_misses"], misses);
  EXPECT_DOUBLE_EQ(r.stats.back()["max"].get<double>(), 100.0);
  EXPECT_EQ(feed.stats().samples_joined, k);
  EXPECT_EQ(feed.stats().overflow, 0);
}

TEST(DashboardLiveFeed, FullRingDropsRecordsWithoutBlocking) {
  FeedConfig c;
  c.ring_capacity = 16;
  LiveFeed feed(c);
  for (std::int64_t k = 0; k < 100; ++k) feed.push(joined(k));
  const auto s = feed.stats();
  EXPECT_EQ(s.samples_pushed, 16);
  EXPECT_EQ(s.overflow, 84);
  feed.process(1.0);
  for (std::int64_t k = 100; k < 110; ++k) feed.push(joined(k));  // room again
  EXPECT_EQ(feed.stats().samples_pushed, 26);
}

TEST(DashboardLiveFeed, ClientThatDoesNotReadIsDroppedOthersKeepReceiving) {
  FeedConfig c;
  c.max_points_per_second = 1e4;  // 1000 points (≈ 150 kB) per tick
  c.burst_points = 2e3;
  c.max_client_bytes = 512 * 1024;
  LiveFeed feed(c);
  auto stalled = feed.subscribe();
  auto reader = feed.subscribe();
  Received r;
  std::int64_t k = 0;
  for (int tick = 1; tick <= 50; ++tick) {
    for (int i = 0; i < 1000; ++i, ++k) feed.push(joined(k));
    feed.process(tick * 0.1);
    collect(*reader, r);  // the reader reads, the stalled one never does
  }
  EXPECT_TRUE(stalled->dropped());
  EXPECT_FALSE(reader->dropped());
  EXPECT_EQ(feed.stats().clients_dropped, 1);
  EXPECT_EQ(feed.stats().clients, 1);
  ASSERT_FALSE(r.k.empty());
  EXPECT_EQ(r.k.back(), k - 1);
  std::string out;
  EXPECT_FALSE(stalled->next(out, std::chrono::milliseconds(0)));  // its HTTP thread ends the stream
}

TEST(DashboardLiveFeed, LateClientGetsMetaHistoryEventsAndTheEndCountersByReason) {
  LiveFeed feed;
  feed.set_meta({{"name", "fig6"}, {"sample_time", 1e-4}});
  for (std::int64_t k = 0; k < 20; ++k) feed.push(joined(k));
  feed.push_event({3, "plant", "watchdog_trip", "{\"missing_samples\":20}"});
  feed.push_event({20, "plant", "end", "{\"rejected_by_reason\":{\"stale\":4,\"non_finite\":1}}"});
  feed.process(0.0);
  feed.process(1.5);
  auto late = feed.subscribe();
  std::string buf, chunk;
  while (late->next(chunk, std::chrono::milliseconds(0)) && !chunk.empty()) buf += chunk;
  const auto msgs = take_sse(buf);
  ASSERT_GE(msgs.size(), 4u);
  EXPECT_EQ(msgs[0].event, "meta");
  EXPECT_EQ(msgs[0].data["name"], "fig6");
  EXPECT_EQ(msgs[1].event, "samples");
  EXPECT_EQ(msgs[1].data["k"].size(), 20u);
  EXPECT_EQ(msgs[2].event, "event");
  EXPECT_EQ(msgs[2].data["kind"], "watchdog_trip");
  EXPECT_EQ(msgs[2].data["detail"]["missing_samples"], 20);
  const auto& stats = msgs.back();
  EXPECT_EQ(stats.event, "stats");
  EXPECT_EQ(stats.data["counters"]["plant"]["rejected_by_reason"]["stale"], 4);
}

TEST(DashboardLiveFeed, SessionPickerListGoesToEveryClientOnlyWhenItChanges) {
  LiveFeed feed;
  auto early = feed.subscribe();
  const nlohmann::json two = nlohmann::json::array(
      {{{"run_id", "00000000000000aa"}, {"name", "fig6"}, {"watched", true}, {"dashboard", "http://127.0.0.1:1/"}},
       {{"run_id", "00000000000000bb"}, {"name", "fig5"}, {"watched", false}, {"dashboard", nullptr}}});
  feed.set_sessions(two);
  feed.set_sessions(two);  // unchanged: not sent again
  std::string buf, chunk;
  while (early->next(chunk, std::chrono::milliseconds(0)) && !chunk.empty()) buf += chunk;
  auto msgs = take_sse(buf);
  int n = 0;
  for (const auto& m : msgs) n += m.event == "sessions";
  EXPECT_EQ(n, 1);
  auto late = feed.subscribe();  // a page opened later gets the list at once
  buf.clear();
  while (late->next(chunk, std::chrono::milliseconds(0)) && !chunk.empty()) buf += chunk;
  msgs = take_sse(buf);
  ASSERT_GE(msgs.size(), 2u);
  EXPECT_EQ(msgs[1].event, "sessions");
  ASSERT_EQ(msgs[1].data.size(), 2u);
  EXPECT_EQ(msgs[1].data[1]["run_id"], "00000000000000bb");
  EXPECT_TRUE(msgs[1].data[0]["watched"].get<bool>());
}
