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

// M4 for every series: a one-sample spike on any signal of a 10⁶-sample run survives the
// decimation to 20 000 rows (the former min/max of q alone showed 703 A of a 6 615 A spike), and
// so do the first and the last sample; rows stay in order, never more than asked.
TEST(DashboardSeries, DecimationKeepsASpikeOnEverySignal) {
  std::vector<SeriesPoint> pts(1'000'000);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    auto& p = pts[i];
    p.k = static_cast<std::int64_t>(i);
    p.t = 1e-4 * static_cast<double>(i);
    const double w = std::sin(1e-3 * static_cast<double>(i));
    p.q_ref = 1.0;
    p.q = w;
    p.current = 10 * w;
    p.current_applied = 10 * w;
    p.tau_dis = 0.1 * w;
    p.tau_hat = 0.1 * w;
    p.latency_us = 50 + w;
  }
  struct Spike {
    double SeriesPoint::*member;
    std::size_t at;
    double value;
  };
  const Spike spikes[] = {{&SeriesPoint::q_ref, 12'345, 3.0},       {&SeriesPoint::q, 98'765, -4.0},
                          {&SeriesPoint::current, 456'789, 6615.0},  {&SeriesPoint::current_applied, 500'001, -6770.0},
                          {&SeriesPoint::tau_dis, 700'003, 9.0},     {&SeriesPoint::tau_hat, 800'009, -9.0},
                          {&SeriesPoint::latency_us, 999'001, 4000.0}};
  for (const auto& sp : spikes) pts[sp.at].*sp.member = sp.value;
  const auto d = decimate_m4(pts, 20'000);
  EXPECT_LE(d.size(), 20'000u);
  EXPECT_GT(d.size(), 10'000u);
  EXPECT_EQ(d.front().k, 0);
  EXPECT_EQ(d.back().k, 999'999);
  for (std::size_t i = 1; i < d.size(); ++i) ASSERT_GT(d[i].k, d[i - 1].k);
  for (const auto& sp : spikes) {
    bool found = false;
    for (const auto& p : d) found |= p.k == static_cast<std::int64_t>(sp.at) && p.*sp.member == sp.value;
    EXPECT_TRUE(found) << "the spike at " << sp.at;
  }
  EXPECT_EQ(decimate_m4(pts, 2'000'000).size(), pts.size());
  EXPECT_LE(decimate_m4(pts, 3).size(), 16u);  // one bucket: its first, last and extremes
}
