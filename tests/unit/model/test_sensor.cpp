#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/model/sensor.hpp"
#include "core/model/servo_plant.hpp"

using namespace doblab;

TEST(Sensor, IdealEncoderAnalogAndNoise) {
  SensorParams p;
  Sensor ideal(p);
  const PlantState s{0.123456789, -2.5, 7.0};
  EXPECT_EQ(ideal.sample(s).q, s.q);
  EXPECT_EQ(ideal.sample(s).v, -2.5);

  p.encoder_counts = 4096;
  Sensor enc(p);
  const double d = 2 * std::numbers::pi / 4096;
  EXPECT_EQ(enc.sample(s).q, d * std::round(s.q / d));
  EXPECT_LE(std::abs(enc.sample(s).q - s.q), d / 2);

  SensorParams a;
  a.velocity_bandwidth = 200.0;
  a.velocity_filter = VelocityFilter::analog;
  EXPECT_EQ(Sensor(a).sample(s).v, 7.0);  // the plant's filter state, sampled
  a.velocity_filter = VelocityFilter::digital;
  EXPECT_EQ(Sensor(a).sample(s).v, -2.5);  // the controller filters

  SensorParams n;
  n.velocity_noise_std = 0.5;
  n.seed = 42;
  Sensor n1(n), n2(n);
  double sum = 0, sq = 0;
  const int N = 50000;
  for (int k = 0; k < N; ++k) {
    const double v1 = n1.sample(s).v, v2 = n2.sample(s).v;
    ASSERT_EQ(v1, v2);  // seeded
    sum += v1 + 2.5;
    sq += (v1 + 2.5) * (v1 + 2.5);
  }
  EXPECT_NEAR(sum / N, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(sq / N), 0.5, 0.01);
}
