#include <gtest/gtest.h>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/design.hpp"

using namespace doblab::analysis;

namespace {
// A request over J_m ∈ [lo, hi] with the PD gains and T_s given, worst-sensitivity criterion.
DesignRequest request(double ts, double lo, double hi, double kp, double kd) {
  DesignRequest r;
  r.sample_time = ts;
  r.inertia_lo = lo;
  r.inertia_hi = hi;
  r.kp = kp;
  r.kd = kd;
  r.minimise_worst_sensitivity = true;
  return r;
}
}  // namespace

TEST(AnalysisDesign, RangeMeetsEq13And14AndStaysStableOverTheInertiaRange) {
  DesignRequest r;
  r.sample_time = 1e-3;
  r.inertia_lo = 0.002;
  r.inertia_hi = 0.004;
  r.kp = 1000;
  r.kd = 250;
  r.delay_samples = 1.0;
  r.margin = 0.0;  // the admissible range's own ends (the default keeps 10 % off them)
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

// The chosen point keeps the margin (default 10 %) off Eq. 13/14 at every inertia: on Fig. 6's loop
// with J_m ∈ [0.002, 0.004] the worst x is 0.9·x_max and ‖S_i‖∞ = 2/(2 − 0.9) = 1.818 < 1/Γ_S = 2;
// with margin 0 the criterion drives J_mn onto the boundary itself (x = 1, ‖S_i‖∞ = 2). C_i leads
// in phase at every inertia (α ≥ 1.01/(1 + g·T_s) at J_hi).
TEST(AnalysisDesign, TheChosenPointKeepsTheMarginAndLeadsInPhase) {
  DesignRequest r = request(1e-4, 0.002, 0.004, 1000, 25);
  const DesignResult d = design(r);
  ASSERT_TRUE(d.range_at_design);
  EXPECT_NEAR(d.worst_x, 0.9 * d.x_max, 1e-6);
  EXPECT_NEAR(d.worst_s_peak, 2.0 / (2.0 - 0.9), 1e-6);
  EXPECT_LT(d.worst_max_pole_modulus, 1.0);
  EXPECT_TRUE(d.phase_lead);
  const double g_ts = d.g_design * r.sample_time;
  EXPECT_GE(d.nominal_inertia / r.inertia_hi, 1.01 / (1.0 + g_ts) * (1 - 1e-9));
  EXPECT_EQ(to_json(d)["phase_lead"]["holds"], true);
  r.margin = 0.0;
  const DesignResult edge = design(r);
  EXPECT_NEAR(edge.worst_x, edge.x_max, 1e-6);  // the boundary: what the margin prevents
  EXPECT_NEAR(edge.worst_s_peak, 1.0 / r.gamma_s, 1e-5);
}

// Fig. 5's loop (one inertia, g_design = 800 rad/s): α = J_mn/J_m above 1.01/(1 + g·T_s) = 0.561;
// a 10× inertia range cannot lead at its heavy end within Eq. 13/14, and says so.
TEST(AnalysisDesign, PhaseLeadIsPreferredAndItsAbsenceFlagged) {
  DesignRequest r = request(1e-3, 0.003, 0.003, 1000, 250);
  const DesignResult d = design(r);
  ASSERT_TRUE(d.range_at_design);
  EXPECT_TRUE(d.phase_lead);
  EXPECT_GT(d.nominal_inertia / 0.003, 1.01 / (1.0 + d.g_design * r.sample_time) * (1 - 1e-9));
  r.inertia_lo = 0.001;
  r.inertia_hi = 0.01;
  const DesignResult wide = design(r);
  ASSERT_TRUE(wide.range_at_design);
  EXPECT_FALSE(wide.phase_lead);
  EXPECT_GT(wide.phase_lead_min_inertia, wide.range_at_design->hi);
  ASSERT_FALSE(wide.warnings.empty());
  EXPECT_NE(wide.warnings.front().find("no phase lead"), std::string::npos) << wide.warnings.front();
}
