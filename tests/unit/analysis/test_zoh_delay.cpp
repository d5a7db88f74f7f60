// Exact ZoH with fractional input delay against the double-integrator closed forms.
#include <gtest/gtest.h>

#include "core/analysis/zoh_delay.hpp"

using namespace doblab::analysis;

TEST(AnalysisZohDelay, DoubleIntegratorWithFractionalDelay) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, 0, 0;
  Eigen::VectorXd b(2);
  b << 0, 1;
  const double t = 1e-3;
  for (double delay : {0.0, 0.25, 1.0, 2.7}) {
    const DelayedZoh z = discretise_with_delay(a, b, t, delay);
    const int d = static_cast<int>(std::floor(delay));
    const double f = delay - d;
    EXPECT_EQ(z.delay.whole, d);
    EXPECT_NEAR(z.delay.fraction, f, 1e-15);
    EXPECT_NEAR(z.phi(0, 1), t, 1e-18);
    const double h = (1 - f) * t;  // new command for (1 − f)·T_s
    EXPECT_NEAR(z.gamma_new(0), h * h / 2, 1e-18);
    EXPECT_NEAR(z.gamma_new(1), h, 1e-18);
    EXPECT_NEAR(z.gamma_old(0), (f * t) * (f * t) / 2 + h * f * t, 1e-18);  // then coasts for h
    EXPECT_NEAR(z.gamma_old(1), f * t, 1e-18);
    EXPECT_NEAR(z.gamma_old(0) + z.gamma_new(0), t * t / 2, 1e-18);
  }
}

TEST(AnalysisZohDelay, SplitsLikeTheCommandTimeline) {
  const SampleDelay s = SampleDelay::from_samples(0.5 + 0.5);
  EXPECT_EQ(s.whole, 1);
  EXPECT_EQ(s.fraction, 0.0);
}
