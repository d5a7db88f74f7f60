#include <gtest/gtest.h>

#include <cmath>

#include "core/rundir/metrics.hpp"

using namespace doblab;

namespace {
std::vector<TrajectoryRow> rows(const std::vector<double>& q, double dt, double q_ref_after, double t0) {
  std::vector<TrajectoryRow> r;
  for (std::size_t k = 0; k < q.size(); ++k) {
    TrajectoryRow row;
    row.k = static_cast<std::int64_t>(k);
    row.t = static_cast<double>(k) * dt;
    row.q_ref = row.t >= t0 ? q_ref_after : 0.0;
    row.q = q[k];
    row.current = (k == 3) ? -7.5 : 1.0;
    r.push_back(row);
  }
  return r;
}
}  // namespace

TEST(Metrics, OvershootSettlingRmsOnSyntheticStep) {
  Scenario s;
  s.controller.reference.type = ReferenceType::step;
  s.controller.reference.amplitude = 2.0;
  s.controller.reference.time = 0.1;
  const std::vector<double> q{0.0, 0.0, 1.0, 2.5, 1.9, 2.03, 1.97, 2.01, 2.0, 2.0};
  const auto r = rows(q, 0.1, 2.0, 0.1);
  const Summary m = summarize(s, r, false, std::nullopt);
  ASSERT_TRUE(m.overshoot_pct.has_value());
  EXPECT_NEAR(*m.overshoot_pct, 25.0, 1e-12);  // (2.5 − 2)/2
  ASSERT_TRUE(m.settling_time_2pct.has_value());
  // band 0.04: sample 4 (1.9) is the last outside; sample 5 at t = 0.5 starts the settled run.
  EXPECT_NEAR(*m.settling_time_2pct, 0.5 - 0.1, 1e-12);
  double sq = 0;
  for (const auto& x : r) sq += (x.q_ref - x.q) * (x.q_ref - x.q);
  EXPECT_NEAR(m.rms_error, std::sqrt(sq / 10), 1e-15);
  EXPECT_EQ(m.max_abs_q, 2.5);
  EXPECT_EQ(m.max_abs_current, 7.5);
  EXPECT_EQ(m.samples, 10);
  EXPECT_FALSE(m.diverged);
}

TEST(Metrics, NegativeStepNotSettledSineAndDiverged) {
  Scenario s;
  s.controller.reference.amplitude = -1.0;
  const std::vector<double> q{0.0, -0.5, -1.1, -0.95, -1.0, -0.9};
  const Summary m = summarize(s, rows(q, 0.1, -1.0, 0.0), false, std::nullopt);
  EXPECT_NEAR(*m.overshoot_pct, 10.0, 1e-9);
  EXPECT_FALSE(m.settling_time_2pct.has_value());  // last sample outside the band
  const std::vector<double> under{0.0, -0.5, -0.9, -1.0};
  EXPECT_NEAR(*summarize(s, rows(under, 0.1, -1.0, 0.0), false, std::nullopt).overshoot_pct, 0.0, 0.0);
  s.controller.reference.type = ReferenceType::sine;
  EXPECT_FALSE(summarize(s, rows(q, 0.1, -1.0, 0.0), false, std::nullopt).overshoot_pct.has_value());
  s.controller.reference.type = ReferenceType::step;
  const Summary d = summarize(s, rows(q, 0.1, -1.0, 0.0), true, 0.5);
  EXPECT_TRUE(d.diverged);
  EXPECT_EQ(*d.t_diverge, 0.5);
  EXPECT_FALSE(d.overshoot_pct.has_value());
}
