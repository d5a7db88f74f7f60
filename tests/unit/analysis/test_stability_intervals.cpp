#include <gtest/gtest.h>

#include "core/analysis/stability_intervals.hpp"

using namespace doblab::analysis;

TEST(AnalysisStabilityIntervals, FindsEveryDisjointIntervalAndOpenEnds) {
  auto stable = [](double p) { return p < 0.1 || (p > 1.2345 && p < 2.5) || p > 50.0; };
  IntervalScan scan;
  scan.min = 1e-4;
  scan.max = 1e4;
  const auto v = stable_intervals(stable, scan);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0].lo, 0.0);
  EXPECT_NEAR(*v[0].hi, 0.1, 1e-9 * 0.1);
  EXPECT_NEAR(v[1].lo, 1.2345, 1e-9 * 1.2345);
  EXPECT_NEAR(*v[1].hi, 2.5, 1e-9 * 2.5);
  EXPECT_NEAR(v[2].lo, 50.0, 1e-9 * 50);
  EXPECT_FALSE(v[2].hi.has_value());
  // Reported ends are on the stable side.
  EXPECT_TRUE(stable(*v[0].hi) && stable(v[1].lo) && stable(*v[1].hi) && stable(v[2].lo));
  EXPECT_TRUE(interval_containing(v, 2.0).has_value());
  EXPECT_FALSE(interval_containing(v, 3.0).has_value());
}

TEST(AnalysisStabilityIntervals, NoneWhenNeverStable) {
  EXPECT_TRUE(stable_intervals([](double) { return false; }, IntervalScan{}).empty());
}
