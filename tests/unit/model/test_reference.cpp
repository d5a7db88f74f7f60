#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/model/reference.hpp"

using namespace doblab;

TEST(Reference, StepAndSmoothStep) {
  ReferenceParams r;
  r.type = ReferenceType::step;
  r.amplitude = 1.5;
  r.time = 0.2;
  EXPECT_EQ(reference_at(r, 0.1999), 0.0);
  EXPECT_EQ(reference_at(r, 0.2), 1.5);
  r.type = ReferenceType::smooth_step;
  r.duration = 0.4;
  EXPECT_EQ(reference_at(r, 0.1), 0.0);
  EXPECT_NEAR(reference_at(r, 0.4), 0.75, 1e-15);  // s = 0.5: 10/8 − 15/16 + 6/32 = 1/2
  const double s = 0.25;
  EXPECT_NEAR(reference_at(r, 0.3), 1.5 * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s), 1e-15);
  EXPECT_EQ(reference_at(r, 0.7), 1.5);
  // zero slope at both ends
  EXPECT_NEAR((reference_at(r, 0.2 + 1e-6) - reference_at(r, 0.2)) / 1e-6, 0.0, 1e-8);
  EXPECT_NEAR((reference_at(r, 0.6) - reference_at(r, 0.6 - 1e-6)) / 1e-6, 0.0, 1e-8);
  EXPECT_NEAR((reference_at(r, 0.4 + 1e-6) - reference_at(r, 0.4 - 1e-6)) / 2e-6, 1.5 * 1.875 / 0.4, 1e-6);
}

TEST(Reference, SineAndChirp) {
  ReferenceParams r;
  r.type = ReferenceType::sine;
  r.amplitude = 2.0;
  r.frequency = 3.0;
  EXPECT_NEAR(reference_at(r, 0.05), 2.0 * std::sin(2 * std::numbers::pi * 3.0 * 0.05), 1e-15);
  r.type = ReferenceType::chirp;
  r.time = 0.1;
  r.f0 = 1.0;
  r.f1 = 5.0;
  r.duration = 2.0;
  EXPECT_EQ(reference_at(r, 0.05), 0.0);
  const double tau = 0.7;
  EXPECT_NEAR(reference_at(r, 0.1 + tau), 2.0 * std::sin(2 * std::numbers::pi * (tau + 4.0 * tau * tau / 4.0)), 1e-12);
  // Phase-continuous at the end of the sweep, then a sine at f1.
  const double tT = 0.1 + 2.0, e = 1e-7;
  const double phase_T = 1.0 * 2.0 + 4.0 * 2.0 / 2.0;
  // Just before T the sweep already runs at f1: same value as the continued sine, to O(e²).
  EXPECT_NEAR(reference_at(r, tT - e), 2.0 * std::sin(2 * std::numbers::pi * (phase_T - 5.0 * e)), 1e-9);
  EXPECT_NEAR(reference_at(r, tT + 0.3), 2.0 * std::sin(2 * std::numbers::pi * (phase_T + 5.0 * 0.3)), 1e-12);
}

TEST(Reference, MinJerkThroughWaypoints) {
  ReferenceParams r;
  r.type = ReferenceType::min_jerk;
  r.waypoints = {{0.1, 0.5}, {0.3, -0.5}, {0.4, -0.5}, {0.6, 1.0}};
  EXPECT_EQ(reference_at(r, 0.0), 0.5);   // before the first waypoint: its position
  EXPECT_EQ(reference_at(r, 0.1), 0.5);
  EXPECT_NEAR(reference_at(r, 0.2), 0.0, 1e-15);  // mid-segment: half way (s = 1/2 → 1/2)
  // t = 0.15 is s = 1/4 of the first segment
  const double s = 0.25, shape = s * s * s * (10 - 15 * s + 6 * s * s);
  EXPECT_NEAR(reference_at(r, 0.15), 0.5 - 1.0 * shape, 1e-15);
  EXPECT_NEAR(reference_at(r, 0.35), -0.5, 1e-15);  // a dwell between equal waypoints
  EXPECT_NEAR(reference_at(r, 0.5), 0.25, 1e-15);
  EXPECT_EQ(reference_at(r, 2.0), 1.0);   // after the last: its position
  // zero velocity at a waypoint: the central difference across t = 0.3 is second order small
  const double h = 1e-5;
  EXPECT_LT(std::abs(reference_at(r, 0.3 + h) - reference_at(r, 0.3 - h)) / (2 * h), 1e-6);
}
