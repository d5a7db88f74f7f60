#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/model/disturbance.hpp"

using namespace doblab;

TEST(Disturbance, LoadStepsSineFriction) {
  DisturbanceParams d;
  d.load_steps = {{0.5, 0.2}, {0.3, -0.05}};
  d.sine = SineLoad{0.1, 4.0};
  d.friction = Friction{0.05, 0.01, 0.002};
  EXPECT_EQ(step_load(d, 0.29), 0.0);
  EXPECT_EQ(step_load(d, 0.3), -0.05);
  EXPECT_NEAR(step_load(d, 0.5), 0.15, 1e-16);
  EXPECT_NEAR(sine_load(d, 0.01), 0.1 * std::sin(2 * std::numbers::pi * 4.0 * 0.01), 1e-17);
  EXPECT_NEAR(friction_torque(d.friction, 0.02), 0.05 * std::tanh(2.0) + 0.002 * 0.02, 1e-17);
  EXPECT_NEAR(friction_torque(d.friction, -0.005), -0.05 * std::tanh(0.5) - 0.002 * 0.005, 1e-17);
  EXPECT_EQ(friction_torque(d.friction, 0.0), 0.0);
  EXPECT_NEAR(disturbance_torque(d, 0.6, 1.0),
              0.15 + 0.1 * std::sin(2 * std::numbers::pi * 4.0 * 0.6) + 0.05 * std::tanh(100.0) + 0.002, 1e-15);
  Friction viscous_only{0.0, 0.01, 0.3};
  EXPECT_EQ(friction_torque(viscous_only, 2.0), 0.6);
}
