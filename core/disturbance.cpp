#include "core/disturbance.hpp"

#include <cmath>
#include <numbers>

namespace doblab {

double step_load(const DisturbanceParams& d, double t) {
  double sum = 0.0;
  for (const auto& s : d.load_steps) {
    if (t >= s.time) sum += s.torque;
  }
  return sum;
}

double sine_load(const DisturbanceParams& d, double t) {
  if (d.sine.amplitude == 0.0) return 0.0;
  return d.sine.amplitude * std::sin(2.0 * std::numbers::pi * d.sine.frequency * t);
}

double friction_torque(const Friction& f, double qdot) {
  double tau = f.viscous * qdot;
  if (f.coulomb != 0.0) tau += f.coulomb * std::tanh(qdot / f.coulomb_velocity);
  return tau;
}

double disturbance_torque(const DisturbanceParams& d, double t, double qdot) {
  return step_load(d, t) + sine_load(d, t) + friction_torque(d.friction, qdot);
}

}  // namespace doblab
