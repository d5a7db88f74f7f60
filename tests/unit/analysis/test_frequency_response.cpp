#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/analysis/frequency_response.hpp"

using namespace doblab::analysis;

TEST(AnalysisFrequencyResponse, PeakRefinementFindsAnInteriorMaximum) {
  const auto grid = frequency_grid(1e-6, 100, 50);
  const Peak p = find_peak([](double t) { return 1.0 / (1e-3 + (t - 1.234567) * (t - 1.234567)); }, grid);
  EXPECT_NEAR(p.theta, 1.234567, 1e-7);
  EXPECT_NEAR(p.value, 1e3, 1e-6);
}

TEST(AnalysisFrequencyResponse, MarginsOfAKnownLoop) {
  // L(z) = k/(z(z − 1)): phase crossover where ∠L = −180°: θ = π/3 (|z − 1| = 1) → |L| = k.
  const double k = 0.25;
  const Response l = [&](double t) {
    const auto z = std::polar(1.0, t);
    return k / (z * (z - 1.0));
  };
  const auto grid = frequency_grid(1e-6);
  const Margins m = loop_margins(l, grid);
  ASSERT_TRUE(m.gain_margin);
  EXPECT_NEAR(*m.gain_margin, 1.0 / k, 1e-9);
  EXPECT_NEAR(*m.gain_margin_theta, std::numbers::pi / 3, 1e-9);
  // |L| = 1 ⇔ |z − 1| = k ⇔ θ_c = 2·asin(k/2); PM = 180° − 90° − θ_c/2 − θ_c (∠L = −θ − (π + θ)/2)
  const double tc = 2 * std::asin(k / 2);
  ASSERT_TRUE(m.phase_margin_deg);
  EXPECT_NEAR(*m.phase_margin_theta, tc, 1e-9);
  const double pm = 180.0 + (-tc - (std::numbers::pi + tc) / 2) * 180.0 / std::numbers::pi;
  EXPECT_NEAR(*m.phase_margin_deg, pm, 1e-7);
  EXPECT_NEAR(*m.delay_margin_samples, pm * std::numbers::pi / 180.0 / tc, 1e-6);
}

TEST(AnalysisFrequencyResponse, BodeIntegralCountsUnstablePoles) {
  // S = (z − 1)/(z − (1 − x)); Jensen: ∫ ln|S| dθ over [−π, π] = −2π·ln max(1, |1 − x|).
  for (double x : {0.5, 1.5, 2.5, 3.0}) {
    const Response l = [&](double t) { return x / (std::polar(1.0, t) - 1.0); };
    const double expected = -2 * std::numbers::pi * std::log(std::max(1.0, std::abs(1 - x)));
    EXPECT_NEAR(bode_integral(l), expected, 1e-8) << x;
  }
}
