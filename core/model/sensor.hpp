// Sensor sampling at t_k = k·T_s (docs/design.md §2):
//   q[k] = Δ·round(q(t_k)/Δ), Δ = 2π/encoder_counts   (exact when no encoder is configured)
//   v[k] = q̇(t_k)  or, with an analog g_v, v_f(t_k) sampled exactly from the plant state;
//          plus seeded Gaussian noise N(0, σ_v²).
// A `digital` g_v is not applied here: the controller filters the samples (velocity_filter.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <random>

#include "core/model/plant_params.hpp"

namespace doblab {

struct PlantState;  // core/model/servo_plant.hpp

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
