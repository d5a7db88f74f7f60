// Sensor sampling at t_k = k·T_s (docs/design.md §2):
//   q[k] = Δ·round(q(t_k)/Δ), Δ = 2π/encoder_counts   (exact when no encoder is configured)
//   v[k] = q̇(t_k)  or, with an analog g_v, v_f(t_k) sampled exactly from the plant state;
//          plus seeded Gaussian noise N(0, σ_v²).
// A `digital` g_v is not applied here: the controller filters the samples (velocity_filter.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <random>

#include "core/model/position_delay.hpp"
#include "core/model/velocity_filter.hpp"

namespace doblab {

struct PlantState;  // core/model/servo_plant.hpp

struct SensorParams {
  std::optional<double> velocity_bandwidth;  // g_v, rad/s; nullopt = ideal velocity
  VelocityFilter velocity_filter = VelocityFilter::digital;
  double velocity_noise_std = 0.0;           // rad/s
  std::optional<std::int64_t> encoder_counts;  // counts per revolution
  std::uint64_t seed = 1;
  PositionDelayParams position_delay;          // q to the controller is q(t_k − (d+f)·T_s)
};


struct Measurement {
  double q = 0.0;
  double v = 0.0;
};

class Sensor {
 public:
  explicit Sensor(const SensorParams& params);
  Measurement sample(const PlantState& s);

 private:
  SensorParams p_;
  bool analog_ = false;
  double quantum_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
};

}  // namespace doblab
