#include <gtest/gtest.h>

#include "core/analysis/closed_forms.hpp"
#include "core/analysis/continuous.hpp"

using namespace doblab::analysis;

TEST(AnalysisContinuous, Eq6IsTheRouthConditionOfTheCharacteristicPolynomial) {
  for (double g : {10.0, 300.0, 750.0, 5000.0}) {
    for (double kd : {5.0, 25.0, 250.0}) {
      const double kp = 1000.0;
      const double amin = closed_form::eq6_alpha_min(g, kp, kd);
      continuous::ContinuousLoop c{amin * 1.001, g, kp, kd, std::nullopt};
      EXPECT_TRUE(continuous::stable(c)) << g << " " << kd;
      EXPECT_TRUE(continuous::eq6_holds(c));
      c.alpha = amin * 0.999;
      EXPECT_FALSE(continuous::stable(c)) << g << " " << kd;
      EXPECT_FALSE(continuous::eq6_holds(c));
      c.alpha = 1e4;  // unbounded above in continuous time
      EXPECT_TRUE(continuous::stable(c));
    }
  }
}

TEST(AnalysisContinuous, Fig5Numbers) {
  EXPECT_NEAR(closed_form::eq6_alpha_min(750, 1000, 250), 1.0 / (1 + 187.5 + 1.0 / 3 + 62.5), 1e-15);
  EXPECT_NEAR(closed_form::eq6_alpha_min(1000, 1000, 25), 1.0 / 26.65, 1e-15);
  const continuous::ContinuousLoop c{1.0, 750, 1000, 250, std::nullopt};
  const auto p = continuous::peaks(c);
  EXPECT_DOUBLE_EQ(p.inner_s.value, 1.0);  // no waterbed with ideal velocity (Eq. 3)
  EXPECT_DOUBLE_EQ(p.inner_t.value, 1.0);
  const continuous::ContinuousLoop f{1.0, 750, 1000, 250, 1000.0};  // finite g_v: peaks > 1 (Eq. 4)
  EXPECT_GT(continuous::peaks(f).inner_s.value, 1.0);
}
