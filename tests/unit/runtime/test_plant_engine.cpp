#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <vector>

#include "core/runtime/plant_engine.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;

namespace {
struct PlantEventRecorder : EventSink {
  std::vector<std::pair<std::string, std::int64_t>> events;
  void event(const std::string& kind, std::int64_t k, const std::string&) override { events.push_back({kind, k}); }
  int count(const std::string& kind) const {
    int n = 0;
    for (const auto& e : events) n += e.first == kind;
    return n;
  }
};
CommandMsg command(std::int64_t k, double current) { return {kAxis, k, current, 0, 0}; }
}  // namespace

TEST(PlantEngine, LockstepValidatesBeforeTheDuplicateShortcut) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml");
  PlantEventRecorder ev;
  PlantEngine e(s, ev, s.mode == TimingMode::lockstep);
  e.begin_sample();
  ASSERT_EQ(e.awaited(), 0);
  EXPECT_EQ(e.offer(command(-1, 0.0), true, 0), Offer::rejected);       // sentinel: horizon
  EXPECT_EQ(e.offer(command(INT64_MIN, 0.0), true, 0), Offer::rejected);
  EXPECT_EQ(e.offer(command(5, 1.0), true, 0), Offer::rejected);        // future: state 5 not sent
  EXPECT_EQ(e.offer(command(0, NAN), true, 0), Offer::rejected);
  EXPECT_EQ(e.offer(command(0, 2.0), false, 0), Offer::rejected);       // foreign
  EXPECT_EQ(e.awaited(), 0);                                             // still waiting for the real one
  EXPECT_EQ(e.offer(command(0, 2.0), true, 0), Offer::applied);
  EXPECT_FALSE(e.awaited());
  EXPECT_EQ(e.offer(command(0, 2.0), true, 0), Offer::duplicate);       // the answer to a resend
  EXPECT_EQ(e.offer(command(0, 3.0), true, 0), Offer::rejected);        // same k, other value: stale
  e.end_interval();
  e.advance();
  const auto& r = e.stats().rejected;
  EXPECT_EQ(r.of(Rejection::horizon), 2);
  EXPECT_EQ(r.of(Rejection::future), 1);
  EXPECT_EQ(r.of(Rejection::non_finite), 1);
  EXPECT_EQ(r.of(Rejection::foreign), 1);
  EXPECT_EQ(r.of(Rejection::stale), 1);
  EXPECT_EQ(e.stats().duplicates, 1);
  // The applied current is what the plant holds in interval 1.
  e.begin_sample();
  EXPECT_EQ(e.loop().record().current_applied, 2.0);
  EXPECT_TRUE(e.deterministic());
}

TEST(PlantEngine, LockstepWatchdogTripsWhenThePeerIsLostAndRecovers) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml");  // watchdog_samples 20
  PlantEventRecorder ev;
  PlantEngine e(s, ev, s.mode == TimingMode::lockstep);
  for (int k = 0; k < 5; ++k) {
    e.begin_sample();
    ASSERT_EQ(e.offer(command(k, 1.5), true, 0), Offer::applied);
    e.end_interval();
    e.advance();
  }
  // The controller is gone (DDS says so) for 25 samples.
  std::int64_t tripped_at = -1;
  for (int k = 5; k < 30; ++k) {
    e.begin_sample();
    e.peer_lost();
    const TelemetryRecord& rec = e.end_interval();
    EXPECT_TRUE(rec.flags & kFlagPeerLost);
    if (tripped_at < 0 && (rec.flags & kFlagWatchdog)) tripped_at = k;
    e.advance();
  }
  EXPECT_EQ(tripped_at, 24);  // the 20th interval without a command: k = 5 + 19
  EXPECT_EQ(ev.count("watchdog_trip"), 1);
  EXPECT_FALSE(e.deterministic());
  e.begin_sample();
  EXPECT_EQ(e.loop().record().current_applied, 0.0);  // safe state
  // Commands return: the first valid one recovers.
  ASSERT_EQ(e.offer(command(30, 0.7), true, 0), Offer::applied);
  EXPECT_FALSE(e.end_interval().flags & kFlagWatchdog);
  EXPECT_EQ(ev.count("watchdog_recover"), 1);
  e.advance();
  e.begin_sample();
  EXPECT_EQ(e.loop().record().current_applied, 0.7);
  EXPECT_EQ(e.end_record()["watchdog_trips"], 1);
  EXPECT_EQ(e.end_record()["commands_given_up"], 25);
}

// Realtime with a 2-sample injected command delay: each command is due 2 intervals after its
// state; on time it is no miss, its latency includes the injected 2 periods, and with
// hold_previous nothing is discarded and the watchdog never trips.
TEST(PlantEngine, RealtimeInjectedDelayIsDueLaterNotLate) {
  for (const char* policy : {"apply_late", "hold_previous"}) {
    const Scenario s = test::paper_scenario(
        "fig6_regulation.yaml",
        {"mode=realtime", "sample_time=0.001", "network.command_delay.samples=2", std::string("realtime.late_policy=") + policy});
    PlantEventRecorder ev;
    PlantEngine e(s, ev, s.mode == TimingMode::lockstep);
    const std::int64_t T = 1'000'000, t0 = 50'000'000;
    std::vector<PlantEngine::Arrival> pending;
    for (std::int64_t j = 0; j < 100; ++j) {
      const std::int64_t start = t0 + j * T;
      e.begin_sample();
      // The answer to state j arrives 100 µs after its stamp, and takes effect 2 T later.
      pending.push_back({{kAxis, j, 0.1, start, start + 50'000}, true, start + 100'000 + 2 * T});
      const TelemetryRecord& rec = e.apply_realtime(pending, start, start + T, T);
      if (j >= 2) {
        EXPECT_FALSE(rec.flags & kFlagDeadlineMiss) << policy << " j=" << j;
        EXPECT_EQ(rec.command_latency_ns, 2 * T + 100'000) << policy << " j=" << j;
      }
      e.advance();
    }
    EXPECT_EQ(e.stats().deadline_misses, 0) << policy;
    EXPECT_EQ(e.stats().commands_late, 0) << policy;
    EXPECT_EQ(e.stats().late_discarded, 0) << policy;
    EXPECT_EQ(e.watchdog().trips(), 0) << policy;
    EXPECT_EQ(e.stats().commands_applied, 98) << policy;
  }
}

TEST(PlantEngine, RealtimeLateCommandsFollowThePolicy) {
  for (const char* policy : {"apply_late", "hold_previous"}) {
    const Scenario s = test::paper_scenario("fig6_regulation.yaml", {"mode=realtime", "sample_time=0.001",
                                                                     std::string("realtime.late_policy=") + policy});
    PlantEventRecorder ev;
    PlantEngine e(s, ev, s.mode == TimingMode::lockstep);
    const std::int64_t T = 1'000'000;
    std::vector<PlantEngine::Arrival> pending;
    for (std::int64_t j = 0; j < 40; ++j) {
      const std::int64_t start = j * T;
      e.begin_sample();
      // Every answer arrives 1.5 periods after its state: one interval late.
      pending.push_back({{kAxis, j, 0.2, start, start}, true, start + 3 * T / 2});
      e.apply_realtime(pending, start, start + T, T);
      e.advance();
    }
    const bool hold = std::string(policy) == "hold_previous";
    EXPECT_EQ(e.stats().commands_late, 39) << policy;
    EXPECT_EQ(e.stats().late_discarded, hold ? 39 : 0) << policy;
    EXPECT_EQ(e.stats().deadline_misses, 40) << policy;
    EXPECT_EQ(e.watchdog().trips(), 0) << policy;  // late but alive: no trip
  }
}

// The latency of every applied command counts, on time or late: the late ones were left out of
// the record and of the figures, which then showed the on-time few (the sample period, not the
// loop). Here 3 of every 4 answers come 1.5 periods after their state (late), the fourth 0.8
// (on time, after the late one that shares its interval).
TEST(PlantEngine, RealtimeLatencyCountsEveryAppliedCommandOnTimeOrLate) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml", {"mode=realtime", "sample_time=0.001"});
  PlantEventRecorder ev;
  PlantEngine e(s, ev, false);
  const std::int64_t T = 1'000'000;
  std::vector<PlantEngine::Arrival> pending;
  int late_records = 0, recorded = 0;
  for (std::int64_t j = 0; j < 400; ++j) {
    const std::int64_t start = j * T;
    e.begin_sample();
    const std::int64_t after = j % 4 == 3 ? 8 * T / 10 : 3 * T / 2;
    pending.push_back({{kAxis, j, 0.2, start, start}, true, start + after});
    const TelemetryRecord& rec = e.apply_realtime(pending, start, start + T, T);
    if (rec.command_latency_ns >= 0) {
      ++recorded;
      late_records += (rec.flags & kFlagLate) != 0 && rec.command_latency_ns == 3 * T / 2;
    }
    e.advance();
  }
  const nlohmann::json end = e.end_record();
  ASSERT_TRUE(end.contains("command_latency_us")) << end.dump();
  // 300 late (1500 µs) and 100 on time (800 µs): all 400 applied.
  EXPECT_EQ(end["command_latency_us"]["count"], 400);
  EXPECT_DOUBLE_EQ(end["command_latency_us"]["p50"].get<double>(), 1500.0);
  EXPECT_DOUBLE_EQ(end["command_latency_us"]["max"].get<double>(), 1500.0);
  EXPECT_EQ(end["command_latency_on_time_us"]["count"], 100);
  EXPECT_DOUBLE_EQ(end["command_latency_on_time_us"]["max"].get<double>(), 800.0);
  EXPECT_DOUBLE_EQ(end["late_fraction"].get<double>(), 0.75);
  EXPECT_EQ(e.stats().commands_late, 300);
  // Each sample's record carries the due command's latency, else the late one's (flagged).
  EXPECT_EQ(recorded, 300);      // every interval but the 100 whose due answer is late
  EXPECT_EQ(late_records, 200);  // the intervals with only a late one
  // Lockstep end records have none of it (nothing wall-clock in them).
  const Scenario ls = test::paper_scenario("fig6_regulation.yaml");  // the engine keeps a reference
  PlantEngine lockstep(ls, ev, true);
  EXPECT_FALSE(lockstep.end_record().contains("command_latency_us"));
}
