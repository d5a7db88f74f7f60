#include <gtest/gtest.h>

#include "core/model/pd.hpp"

using namespace doblab;

TEST(Pd, DerivativeOnErrorIsBackwardEuler) {
  const PdGains g{1000.0, 25.0, DerivativeOn::error, 1e-4};
  PdState s;
  // e[−1] = 0: the first sample kicks with K_D·e[0]/T_s.
  EXPECT_NEAR(pd_step(g, s, 1.0, 0.0), 1000.0 + 25.0 * 1.0 / 1e-4, 1e-9);
  EXPECT_NEAR(pd_step(g, s, 1.0, 0.1), 1000.0 * 0.9 + 25.0 * (0.9 - 1.0) / 1e-4, 1e-9);
  EXPECT_NEAR(pd_step(g, s, 0.5, 0.2), 1000.0 * 0.3 + 25.0 * (0.3 - 0.9) / 1e-4, 1e-9);
}

TEST(Pd, DerivativeOnMeasurementHasNoKick) {
  const PdGains g{1000.0, 25.0, DerivativeOn::measurement, 1e-4};
  PdState s;
  EXPECT_NEAR(pd_step(g, s, 1.0, 0.2), 1000.0 * 0.8, 1e-9);  // q[−1] = q[0]
  EXPECT_NEAR(pd_step(g, s, 1.0, 0.3), 1000.0 * 0.7 - 25.0 * 0.1 / 1e-4, 1e-7);
  EXPECT_NEAR(pd_step(g, s, 2.0, 0.3), 1000.0 * 1.7, 1e-9);  // a reference jump gives no kick
}
