// The one readiness rule of the nodes (core/runtime/readiness.hpp) on a fake clock: ready as
// soon as every condition holds at once; otherwise the first condition that did not hold at
// the deadline is the reason, a stop ends the wait at once, and the wait never passes its
// deadline.
#include <gtest/gtest.h>

#include "core/runtime/readiness.hpp"
#include "tests/unit/runtime/driver_fakes.hpp"

using namespace doblab;
using namespace doblab::runtime;

namespace {
constexpr std::int64_t kMilli = 1'000'000;
}  // namespace

TEST(Readiness, ReadyWhenEveryConditionHoldsAtOnce) {
  test::FakeClock clock;
  // The controller joins at 12 ms, its reader matches at 30 ms.
  std::vector<ReadinessCondition> c{
      {"no doblab-controller joined the session", [&] { return clock.now >= 12 * kMilli; }},
      {"no doblab-controller subscribed to doblab/state", [&] { return clock.now >= 30 * kMilli; }}};
  EXPECT_EQ(await_readiness(c, 1000 * kMilli, clock), std::nullopt);
  EXPECT_EQ(clock.now, 30 * kMilli);  // polled every 5 ms: ready at the first check after 30 ms
  EXPECT_EQ(clock.sleeps.size(), 6u);
}

TEST(Readiness, TheFirstUnmetConditionAtTheDeadlineIsTheReason) {
  test::FakeClock clock;
  bool monitor_joined = false;
  std::vector<ReadinessCondition> c{
      {"no doblab-controller joined the session", [&] { return clock.now >= 10 * kMilli; }},
      {"no doblab-monitor joined the session", [&] { return monitor_joined; }},
      {"no doblab-monitor subscribed to doblab/telemetry", [] { return false; }}};
  EXPECT_EQ(await_readiness(c, 100 * kMilli, clock), "no doblab-monitor joined the session");
  EXPECT_EQ(clock.now, 100 * kMilli);  // the deadline, never later
  for (auto d : clock.sleeps) EXPECT_LE(d, 100 * kMilli);
  // Before the controller's time it is the controller that is missing.
  test::FakeClock early;
  std::vector<ReadinessCondition> e{{"no doblab-controller joined the session", [&] { return early.now >= 10 * kMilli; }},
                                    {"never", [] { return false; }}};
  EXPECT_EQ(await_readiness(e, 7 * kMilli, early), "no doblab-controller joined the session");
  EXPECT_EQ(early.now, 7 * kMilli);
  monitor_joined = true;
  test::FakeClock again;
  EXPECT_EQ(await_readiness({c[0], c[1]}, 100 * kMilli, again), std::nullopt);
}

TEST(Readiness, AStopEndsTheWaitAndAConditionThatBecomesFalseAgainCounts) {
  test::FakeClock clock;
  clock.stop = [&] { return clock.now >= 20 * kMilli; };
  std::vector<ReadinessCondition> c{{"no doblab-plant publishes doblab/state", [] { return false; }}};
  EXPECT_EQ(await_readiness(c, 10'000 * kMilli, clock), "no doblab-plant publishes doblab/state");
  EXPECT_EQ(clock.now, 20 * kMilli);
  // A peer that matched and left again is not ready: all conditions must hold at one check.
  test::FakeClock flap;
  std::vector<ReadinessCondition> f{
      {"a", [&] { return flap.now < 10 * kMilli || flap.now >= 40 * kMilli; }},
      {"b", [&] { return flap.now >= 15 * kMilli; }}};
  EXPECT_EQ(await_readiness(f, 1000 * kMilli, flap), std::nullopt);
  EXPECT_EQ(flap.now, 40 * kMilli);
}

// A joining peer's rule: each condition in turn, each within the timeout; one that held is not
// checked again (a match that flaps while a fault restarts a peer does not hold the rest up).
TEST(Readiness, InOrderEachConditionWithinTheTimeoutAndNotCheckedAgain) {
  test::FakeClock clock;
  int checks_of_first = 0;
  std::vector<ReadinessCondition> c{
      {"no doblab-plant publishes doblab/state", [&] { ++checks_of_first; return clock.now >= 10 * kMilli && clock.now < 20 * kMilli; }},
      {"no doblab-plant publishes doblab/event", [&] { return clock.now >= 60 * kMilli; }}};
  // All at once never: the first holds only in [10, 20) ms, the second from 60 ms.
  test::FakeClock once;
  std::vector<ReadinessCondition> a{{c[0].unmet, [&] { return once.now >= 10 * kMilli && once.now < 20 * kMilli; }},
                                    {c[1].unmet, [&] { return once.now >= 60 * kMilli; }}};
  EXPECT_EQ(await_readiness(a, 100 * kMilli, once), "no doblab-plant publishes doblab/state");
  // In order: the first at 10 ms, then the second within its own 50 ms → ready at 60 ms.
  EXPECT_EQ(await_readiness_in_order(c, 50 * kMilli, clock), std::nullopt);
  EXPECT_EQ(clock.now, 60 * kMilli);
  EXPECT_EQ(checks_of_first, 3);  // at 0, 5 and 10 ms, never after it held
  // Each within its own timeout: the second's 50 ms run from when the first held.
  test::FakeClock late;
  std::vector<ReadinessCondition> l{{"first", [&] { return late.now >= 40 * kMilli; }},
                                    {"second", [&] { return late.now >= 85 * kMilli; }}};
  EXPECT_EQ(await_readiness_in_order(l, 50 * kMilli, late), std::nullopt);
  EXPECT_EQ(late.now, 85 * kMilli);
  test::FakeClock never;
  EXPECT_EQ(await_readiness_in_order({{"first", [] { return true; }}, {"second", [] { return false; }}}, 50 * kMilli, never),
            "second");
  EXPECT_EQ(never.now, 50 * kMilli);
}
