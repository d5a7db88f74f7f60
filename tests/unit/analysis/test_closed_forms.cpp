// Closed forms (closed_forms.hpp) against the numerical path (loop_model + frequency_response).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/closed_forms.hpp"
#include "core/scenario/config.hpp"

using namespace doblab;
using namespace doblab::analysis;

namespace {
LoopParams paper_loop(double ts, double alpha, double g, double kp, double kd) {
  LoopParams p;
  p.sample_time = ts;
  p.alpha = alpha;
  p.dob_bandwidth = g;
  p.kp = kp;
  p.kd = kd;
  return p;
}
}  // namespace

TEST(AnalysisClosedForms, InnerLoopPeaksAndPoleOnAGridOfX) {
  for (double x = 0.02; x < 1.995; x += 0.0625) {
    // x = α·g·T_s with T_s = 1e-3 and α = 1.
    const LoopParams p = paper_loop(1e-3, 1.0, x / 1e-3, 1000.0, 25.0);
    const InnerLoopResult r = analyze_inner(p, AnalysisOptions{});
    ASSERT_FALSE(r.poles.empty());
    EXPECT_NEAR(r.pole.real(), closed_form::inner_pole(x), 1e-9) << x;
    EXPECT_EQ(r.pole.imag(), 0.0);
    EXPECT_TRUE(r.stable);
    EXPECT_EQ(r.oscillatory, x > 1.0) << x;
    EXPECT_NEAR(r.s_peak.value, closed_form::sensitivity_peak(x), 1e-9 * closed_form::sensitivity_peak(x)) << x;
    EXPECT_NEAR(r.t_peak.value, closed_form::complementary_peak(x), 1e-9 * closed_form::complementary_peak(x)) << x;
    EXPECT_NEAR(r.s_peak.theta, std::numbers::pi, 1e-12);  // ‖S_i‖∞ at Nyquist
    if (x > 1.0) {
      EXPECT_NEAR(r.t_peak.theta, std::numbers::pi, 1e-12);
    }
    EXPECT_NEAR(r.bode_integral, 0.0, 1e-8) << x;  // Eq. 8
  }
}

TEST(AnalysisClosedForms, InnerLoopResponseIsEq7Pointwise) {
  const double x = 0.8;
  const LoopParams p = paper_loop(1e-3, 1.6, x / 1.6e-3, 1000.0, 25.0);
  const Response l = loop_gain(compose_loop(p, LoopBreak::inner_open));
  for (double t : {1e-4, 0.01, 0.3, 1.0, 2.0, 3.0, std::numbers::pi}) {
    const auto z = std::polar(1.0, t);
    const auto s = 1.0 / (1.0 + l(t));
    EXPECT_NEAR(std::abs(s - closed_form::inner_sensitivity(x, z)), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(l(t) / (1.0 + l(t)) - closed_form::inner_complementary(x, z)), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(l(t) - x / (z - 1.0)), 0.0, 1e-9 * std::abs(x / (z - 1.0)));
  }
}

TEST(AnalysisClosedForms, TimeAlignedVariantGivesItsOwnLoop) {
  LoopParams p = paper_loop(1e-3, 1.0, 500.0, 1000.0, 25.0);
  p.dob_variant = DobVariant::time_aligned;
  const double gts = p.dob_bandwidth * p.sample_time;
  const Response l = loop_gain(compose_loop(p, LoopBreak::inner_open));
  for (double t : {0.01, 0.5, 2.0, std::numbers::pi}) {
    const auto z = std::polar(1.0, t);
    const auto expected = p.x() / ((1.0 + gts) * (z - 1.0));
    EXPECT_NEAR(std::abs(l(t) - expected), 0.0, 1e-9 * std::abs(expected));
  }
}

TEST(AnalysisClosedForms, InnerLoopUnstableAtXEqualTwoExactly) {
  const LoopParams p = paper_loop(1e-3, 1.0, 2000.0, 1000.0, 250.0);  // x = 2
  ASSERT_EQ(p.x(), 2.0);
  const InnerLoopResult r = analyze_inner(p, AnalysisOptions{});
  EXPECT_FALSE(r.stable);
  EXPECT_NEAR(r.pole.real(), -1.0, 1e-12);
  EXPECT_FALSE(is_stable(outer_poles(p)));
  const LoopParams inside = paper_loop(1e-3, 1.0, 2000.0 * (1 - 1e-6), 1000.0, 250.0);
  EXPECT_TRUE(analyze_inner(inside, AnalysisOptions{}).stable);
}

TEST(AnalysisClosedForms, Eq13And14Limits) {
  EXPECT_DOUBLE_EQ(closed_form::eq13_x_max(0.5), 1.0);
  EXPECT_DOUBLE_EQ(closed_form::eq14_x_max(0.5), 4.0 / 3.0);
  // The limits are where the numerical peaks reach 1/Γ.
  for (double gamma : {0.2, 0.5, 0.8}) {
    const double xs = closed_form::eq13_x_max(gamma);
    const InnerLoopResult rs = analyze_inner(paper_loop(1e-3, 1.0, xs / 1e-3, 1000, 25), AnalysisOptions{gamma, 0.5});
    EXPECT_NEAR(rs.s_peak.value, 1.0 / gamma, 1e-9 / gamma);
    const double xt = closed_form::eq14_x_max(gamma);
    const InnerLoopResult rt = analyze_inner(paper_loop(1e-3, 1.0, xt / 1e-3, 1000, 25), AnalysisOptions{0.5, gamma});
    EXPECT_NEAR(rt.t_peak.value, 1.0 / gamma, 1e-9 / gamma);
  }
}

TEST(AnalysisClosedForms, PositionBreakIsEq15) {
  for (const auto& p : {paper_loop(1e-3, 1.0, 750.0, 1000.0, 250.0), paper_loop(1e-4, 1.0, 1000.0, 1000.0, 25.0),
                        paper_loop(1e-3, 0.01, 750.0, 1000.0, 250.0)}) {
    const Response l = loop_gain(compose_loop(p, LoopBreak::position));
    for (double t : {1e-3, 0.05, 0.5, 1.5, 3.0, std::numbers::pi}) {
      const auto expected = closed_form::eq15_loop(p.alpha, p.dob_bandwidth, p.sample_time, p.kp, p.kd, std::polar(1.0, t));
      // (z + 1) of G_P makes L(−1) = 0: an absolute floor there.
      EXPECT_NEAR(std::abs(l(t) - expected), 0.0, 1e-9 * std::abs(expected) + 1e-15) << t;
    }
  }
}

TEST(AnalysisClosedForms, PaperCasesFromConfig) {
  for (const char* name : {"fig5.yaml", "fig6_regulation.yaml", "fig6_regulation_g15000.yaml"}) {
    // the closed forms are for the double integrator: b = 0 (viscous friction is in G_P)
    const Scenario s = load_scenario(std::string(DOBLAB_SOURCE_DIR) + "/config/paper/" + name,
                                     {"plant.disturbance.friction.viscous=0"});
    const AnalysisResult r = analyze(s);
    ASSERT_TRUE(r.inner.closed_form_applies);
    EXPECT_FALSE(analyze(load_scenario(std::string(DOBLAB_SOURCE_DIR) + "/config/paper/" + name,
                                       {"plant.disturbance.friction.viscous=0.002"}))
                     .inner.closed_form_applies);
    EXPECT_NEAR(r.inner.pole.real(), 1.0 - r.x, 1e-9) << name;
    EXPECT_NEAR(r.inner.s_peak.value, closed_form::sensitivity_peak(r.x), 1e-9) << name;
    EXPECT_NEAR(r.inner.t_peak.value, closed_form::complementary_peak(r.x), 1e-9) << name;
    EXPECT_NEAR(r.inner.s_peak.value, r.inner.s_peak_closed_form, 1e-9);
    EXPECT_EQ(r.continuous.eq6_holds, true);
  }
}
