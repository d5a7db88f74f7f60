#include "core/model/sensor.hpp"

#include "core/model/servo_plant.hpp"

#include <cmath>
#include <numbers>

namespace doblab {

Sensor::Sensor(const SensorParams& params)
    : p_(params), rng_(params.seed), noise_(0.0, params.velocity_noise_std > 0 ? params.velocity_noise_std : 1.0) {
  analog_ = p_.velocity_bandwidth.has_value() && p_.velocity_filter == VelocityFilter::analog;
  if (p_.encoder_counts) quantum_ = 2.0 * std::numbers::pi / static_cast<double>(*p_.encoder_counts);
}

Measurement Sensor::sample(const PlantState& s) {
  Measurement m;
  m.q = quantum_ > 0.0 ? quantum_ * std::round(s.q / quantum_) : s.q;
  m.v = analog_ ? s.v_filter : s.qdot;
  if (p_.velocity_noise_std > 0.0) m.v += noise_(rng_);
  return m;
}

}  // namespace doblab
