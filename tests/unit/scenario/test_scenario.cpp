#include <gtest/gtest.h>

#include "core/scenario/config.hpp"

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

TEST(Scenario, SamplesRoundAndEnumNames) {
  doblab::Scenario s;
  s.sample_time = 1e-3;
  s.duration = 0.3;  // 0.3/1e-3 = 299.99999999999994 in binary: still 300 samples
  EXPECT_EQ(s.samples(), 300);
  s.duration = 0.0015;
  EXPECT_EQ(s.samples(), 1);
  EXPECT_STREQ(doblab::to_string(doblab::DobVariant::time_aligned), "time_aligned");
  EXPECT_STREQ(doblab::to_string(doblab::LossModel::gilbert_elliott), "gilbert_elliott");
  EXPECT_STREQ(doblab::to_string(doblab::VelocityFilter::analog), "analog");
  doblab::DelayParams d;
  d.samples = 2;
  d.fraction = 0.25;
  EXPECT_EQ(d.nominal_samples(), 2.25);
}
