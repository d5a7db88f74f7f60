#include <gtest/gtest.h>

#include "core/config.hpp"

TEST(Scenario, AlphaAndX) {
  doblab::Scenario s;
  s.plant.inertia = 0.003;
  s.plant.torque_constant = 0.25;
  s.controller.nominal_inertia = 0.0015;
  s.controller.nominal_torque_constant = 0.25;
  s.controller.dob_bandwidth = 1000;
  s.sample_time = 1e-4;
  EXPECT_DOUBLE_EQ(s.alpha(), 0.5);
  EXPECT_DOUBLE_EQ(s.x(), 0.05);
  s.duration = 1.0;
  EXPECT_EQ(s.samples(), 10000);
}
