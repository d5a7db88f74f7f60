#include <gtest/gtest.h>

#include "core/loop/delay_line.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

namespace {
Scenario with(const std::string& set) { return test::paper_scenario("fig6_regulation.yaml", {set}); }
}  // namespace

TEST(DelayLine, SimulatedTimeFateIsTheLinkModelsStream) {
  const Scenario s = with("network.command_delay={samples: 1, fraction: 0.25, jitter: {distribution: uniform, scale: 0.5}}");
  DelayLine<> line(s, FaultPath::command);
  LinkModel reference = LinkModel::of(s, FaultPath::command);
  for (std::int64_t k = 0; k < 50; ++k) {
    const LinkDecision a = line.fate(k), b = reference.next(k);
    EXPECT_EQ(a.lost, b.lost);
    EXPECT_EQ(a.delay_samples, b.delay_samples);
    EXPECT_GE(a.delay_samples, 1.25);
    EXPECT_LT(a.delay_samples, 1.75);
  }
}

TEST(DelayLine, WallTimeReleasesAtArrivalPlusTheDrawnDelayInReleaseOrder) {
  // fig6: T_s = 100 µs; 2.5 samples: released 250 µs after arrival.
  const Scenario s = with("network.state_delay={samples: 2, fraction: 0.5}");
  ASSERT_DOUBLE_EQ(s.sample_time, 1e-4);
  DelayLine<int> line(s, FaultPath::state);
  EXPECT_TRUE(line.admit(0, 10, 1'000'000));
  EXPECT_TRUE(line.admit(1, 11, 1'010'000));
  EXPECT_EQ(line.next_release(), 1'250'000);
  DelayLine<int>::Held h;
  EXPECT_FALSE(line.pop_due(1'250'000, h));  // released strictly before the bound only
  ASSERT_TRUE(line.pop_due(1'250'001, h));
  EXPECT_EQ(h.sample, 10);
  EXPECT_EQ(h.release_ns, 1'250'000);
  EXPECT_FALSE(line.pop_due(1'250'001, h));
  ASSERT_TRUE(line.pop_due(0, h, /*all=*/true));  // a flush takes what is left
  EXPECT_EQ(h.sample, 11);
  EXPECT_EQ(h.release_ns, 1'260'000);
  EXPECT_EQ(line.held(), 0u);
}

TEST(DelayLine, WallTimeLosesWhatTheLinkModelLoses) {
  const Scenario s = with("network.loss.state=0.3");
  DelayLine<int> line(s, FaultPath::state);
  LinkModel reference = LinkModel::of(s, FaultPath::state);
  int lost = 0;
  for (int k = 0; k < 1000; ++k) {
    const bool admitted = line.admit(k, k, k * 1000);
    EXPECT_EQ(admitted, !reference.next(k).lost);
    lost += admitted ? 0 : 1;
  }
  EXPECT_GT(lost, 230);  // ≈ 300 of 1000
  EXPECT_LT(lost, 370);
  // Equal release instants come out in arrival order.
  DelayLine<int>::Held h;
  int last = -1;
  while (line.pop_due(0, h, true)) {
    EXPECT_GT(h.sample, last);
    last = h.sample;
  }
}
