#include <gtest/gtest.h>

#include <cmath>

#include "dashboard/series.hpp"

using namespace doblab::dashboard;

TEST(DashboardSeries, PickEvenlyKeepsTheLastAndSpacesEvenly) {
  EXPECT_EQ(pick_evenly(10, 5), (std::vector<std::size_t>{1, 3, 5, 7, 9}));
  EXPECT_EQ(pick_evenly(10, 3), (std::vector<std::size_t>{3, 6, 9}));
  EXPECT_EQ(pick_evenly(4, 9), (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_TRUE(pick_evenly(0, 3).empty());
  EXPECT_TRUE(pick_evenly(5, 0).empty());
  const auto big = pick_evenly(10007, 200);
  ASSERT_EQ(big.size(), 200u);
  EXPECT_EQ(big.back(), 10006u);
  for (std::size_t i = 1; i < big.size(); ++i) {
    const auto gap = big[i] - big[i - 1];
    EXPECT_TRUE(gap == 50 || gap == 51) << i;
  }
}

TEST(DashboardSeries, ColumnarJsonWithNullForUnknown) {
  SeriesPoint a;
  a.k = 7;
  a.t = 7e-4;
  a.q = 0.5;
  a.misses = 3;
  const auto j = series_json({a, a});
  for (const auto& c : series_columns()) ASSERT_TRUE(j.contains(c)) << c;
  EXPECT_EQ(j.size(), series_columns().size());
  EXPECT_EQ(j["k"][1], 7);
  EXPECT_DOUBLE_EQ(j["q"][0].get<double>(), 0.5);
  EXPECT_TRUE(j["latency_us"][0].is_null());
  EXPECT_TRUE(j["q_ref"][0].is_null());
  EXPECT_EQ(j["misses"][0], 3);
}

TEST(DashboardSeries, SseMessageIsOneEventWithOneDataLine) {
  EXPECT_EQ(sse_message("samples", "{\"a\":1}", 42), "id: 42\nevent: samples\ndata: {\"a\":1}\n\n");
  EXPECT_EQ(sse_message("x", "a\nb", 1), "id: 1\nevent: x\ndata: a b\n\n");  // a newline would split the field
}

TEST(DashboardSeries, LatencyPercentilesAreNearestRankAndBinsAreDecadeTenths) {
  LatencyStats s;
  for (int i = 1; i <= 1000; ++i) s.add(static_cast<double>(i));  // 1 … 1000 µs
  s.add(-1.0);                                                    // "no command": ignored
  s.add(std::nan(""));
  EXPECT_EQ(s.count(), 1000);
  EXPECT_DOUBLE_EQ(s.percentile(0.50), 500.0);
  EXPECT_DOUBLE_EQ(s.percentile(0.99), 990.0);
  EXPECT_DOUBLE_EQ(s.max(), 1000.0);
  const auto j = s.json();
  const auto& counts = j["counts"];
  const auto& edges = j["edges_us"];
  ASSERT_EQ(counts.size(), edges.size() + 1);
  std::int64_t total = 0;
  for (const auto& c : counts) total += c.get<std::int64_t>();
  EXPECT_EQ(total, 1000);
  // [1, 10^0.1) = {1}: one value; [100, 10^2.1≈125.9) = 100..125: 26 values.
  EXPECT_EQ(counts[1], 1);
  EXPECT_EQ(counts[21], 26);
  EXPECT_NEAR(edges[20].get<double>(), 100.0, 1e-9);
}
