#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <vector>

#include "core/runtime/controller_engine.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;

namespace {
struct Recorder : EventSink {
  std::vector<std::string> kinds;
  void event(const std::string& kind, std::int64_t, const std::string&) override { kinds.push_back(kind); }
};
auto clock0 = [] { return std::int64_t{0}; };
StateMsg state(std::int64_t k, double q, double v) { return {kAxis, k, 1e-4 * static_cast<double>(k), q, v, 100 + k}; }
}  // namespace

TEST(ControllerEngine, AnswersWithTheSameStepAsSimulate) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml");
  Recorder ev;
  ControllerEngine e(s, ev);
  const ControllerConfig cc = ControllerConfig::from(s);
  ControllerState cs;
  for (std::int64_t k = 0; k < 50; ++k) {
    const double q = 0.01 * static_cast<double>(k), v = 0.3;
    const ControllerReply r = e.on_state(state(k, q, v), true, 0, clock0);
    const ControllerOutput ref = controller_step(cc, cs, k, q, v);
    ASSERT_EQ(r.kind, ControllerReply::answer);
    EXPECT_EQ(r.command.current, ref.current) << k;  // bit for bit
    EXPECT_EQ(r.command.k, k);
    EXPECT_EQ(r.command.state_stamp_ns, 100 + k);
  }
  EXPECT_TRUE(ev.kinds.empty());
}

TEST(ControllerEngine, ValidatesBeforeAnyResendAndNoSentinelMatches) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml");  // 10 000 samples
  Recorder ev;
  ControllerEngine e(s, ev);
  // k = −1 and INT64_MIN before the first genuine state: out of the horizon, nothing answered.
  EXPECT_EQ(e.on_state(state(-1, 0, 0), true, 0, clock0).reason, Rejection::horizon);
  EXPECT_EQ(e.on_state(state(INT64_MIN, 0, 0), true, 0, clock0).reason, Rejection::horizon);
  EXPECT_EQ(e.on_state(state(1'000'000'000'000LL, 0, 0), true, 0, clock0).reason, Rejection::horizon);
  EXPECT_EQ(e.on_state(state(10'000, 0, 0), true, 0, clock0).reason, Rejection::horizon);  // = samples
  const ControllerReply first = e.on_state(state(0, 0.0, 0.0), true, 0, clock0);
  ASSERT_EQ(first.kind, ControllerReply::answer);
  EXPECT_EQ(e.on_state(state(1, 0.001, 0.2), true, 0, clock0).kind, ControllerReply::answer);
  // A resend of state 0 (same values) is answered with the very same command.
  const ControllerReply again = e.on_state(state(0, 0.0, 0.0), true, 0, clock0);
  ASSERT_EQ(again.kind, ControllerReply::resend);
  EXPECT_EQ(again.command.current, first.command.current);
  // NaN with a recent k: validation first, no resend shortcut.
  EXPECT_EQ(e.on_state(state(0, NAN, 0.0), true, 0, clock0).reason, Rejection::non_finite);
  // The same k with other values is not a resend.
  EXPECT_EQ(e.on_state(state(0, 0.5, 0.0), true, 0, clock0).reason, Rejection::stale);
  EXPECT_EQ(e.on_state(state(2, 1e13, 0.0), true, 0, clock0).reason, Rejection::absurd);
  StateMsg axis = state(2, 0, 0);
  axis.axis = 7;
  EXPECT_EQ(e.on_state(axis, true, 0, clock0).reason, Rejection::wrong_axis);
  // From a writer outside the session: foreign, whatever it carries.
  EXPECT_EQ(e.on_state(state(2, 0.002, 0.2), false, 0, clock0).reason, Rejection::foreign);
  EXPECT_EQ(e.last_k(), 1);
  const auto end = e.end_record();
  EXPECT_EQ(end["rejected_by_reason"]["horizon"], 4);
  EXPECT_EQ(end["rejected_by_reason"]["non_finite"], 1);
  EXPECT_EQ(end["rejected_by_reason"]["stale"], 1);
  EXPECT_EQ(end["rejected_by_reason"]["foreign"], 1);
  EXPECT_EQ(end["duplicates"], 1);
  EXPECT_EQ(end["steps"], 2);
}
