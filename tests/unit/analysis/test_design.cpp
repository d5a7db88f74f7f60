#include <gtest/gtest.h>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/design.hpp"

using namespace doblab::analysis;

TEST(AnalysisDesign, RangeMeetsEq13And14AndStaysStableOverTheInertiaRange) {
  DesignRequest r;
  r.sample_time = 1e-3;
  r.inertia_lo = 0.002;
  r.inertia_hi = 0.004;
  r.kp = 1000;
  r.kd = 250;
  r.delay_samples = 1.0;
  const DesignResult d = design(r);
  ASSERT_TRUE(d.feasible);
  ASSERT_TRUE(d.range_at_design);
  EXPECT_LE(d.g_design, d.g_max);
  for (double jmn : {d.range_at_design->lo * 1.0001, d.nominal_inertia, d.range_at_design->hi * 0.9999}) {
    for (double jm : {r.inertia_lo, 0.003, r.inertia_hi}) {
      LoopParams p;
      p.sample_time = r.sample_time;
      p.alpha = jmn / jm;
      p.dob_bandwidth = d.g_design;
      p.kp = r.kp;
      p.kd = r.kd;
      p.delay_samples = r.delay_samples;
      EXPECT_TRUE(is_stable(outer_poles(p))) << jmn << " " << jm;
      EXPECT_LE(p.x(), d.x_max * (1 + 1e-9));
    }
  }
  // Just above the admissible range the worst case (J_m = J_lo) breaks Eq. 13/14 or stability.
  const double above = d.range_at_design->hi * 1.01;
  LoopParams p;
  p.sample_time = r.sample_time;
  p.alpha = above / r.inertia_lo;
  p.dob_bandwidth = d.g_design;
  p.kp = r.kp;
  p.kd = r.kd;
  p.delay_samples = 1.0;
  EXPECT_TRUE(p.x() > d.x_max || !is_stable(outer_poles(p)));
  EXPECT_LT(d.worst_max_pole_modulus, 1.0);
  EXPECT_LE(d.worst_s_peak, 1.0 / r.gamma_s);
}

TEST(AnalysisDesign, LargestBandwidthClosesTheRange) {
  DesignRequest r;
  r.sample_time = 1e-3;
  r.inertia_lo = 0.001;
  r.inertia_hi = 0.01;
  r.kp = 1000;
  r.kd = 250;
  r.delay_samples = 2.0;
  r.max_bandwidth = 1e4;
  const DesignResult d = design(r);
  if (d.feasible && !d.limited_by_cap) {
    EXPECT_TRUE(admissible_nominal_inertia(r, d.g_max).has_value());
    EXPECT_FALSE(admissible_nominal_inertia(r, d.g_max * (1 + 1e-6)).has_value());
  }
}

TEST(AnalysisDesign, RejectsBadRequests) {
  DesignRequest r;
  r.inertia_lo = 0.004;
  r.inertia_hi = 0.002;
  EXPECT_THROW(design(r), std::invalid_argument);
}
