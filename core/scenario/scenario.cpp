#include "core/scenario/scenario.hpp"

#include <cmath>

namespace doblab {

std::int64_t Scenario::samples() const {
  // Round so that 1.0 s at 1e-4 s gives 10000 samples despite binary fractions.
  return static_cast<std::int64_t>(std::floor(duration / sample_time + 1e-9));
}

double Scenario::alpha() const {
  return controller.nominal_inertia * plant.torque_constant /
         (plant.inertia * controller.nominal_torque_constant);
}

const char* to_string(TimingMode m) { return m == TimingMode::lockstep ? "lockstep" : "realtime"; }
const char* to_string(DobVariant v) {
  switch (v) {
    case DobVariant::paper: return "paper";
    case DobVariant::time_aligned: return "time_aligned";
    case DobVariant::off: return "off";
  }
  return "?";
}
Scenario axis_scenario(const Scenario& s, std::size_t i) {
  Scenario a = s;
  a.plant = s.axes.at(i).plant;
  a.controller = s.axes.at(i).controller;
  // The joint's own faults (`axis: i`), and the robot's (no axis: payload_change) for joint 0,
  // whose plant engine announces them; each keeps its index (its events, its random stream).
  a.faults.faults.clear();
  for (const Fault& f : s.faults.faults) {
    if (f.axis ? *f.axis == i : i == 0) a.faults.faults.push_back(f);
  }
  a.expect = {};
  a.robot.reset();
  a.axes.clear();
  return a;
}

const char* to_string(RobotModel m) { return m == RobotModel::planar_2r ? "planar_2r" : "independent"; }
const char* to_string(ControllerProcesses p) { return p == ControllerProcesses::one ? "one" : "per_axis"; }
const char* to_string(DerivativeOn d) { return d == DerivativeOn::error ? "error" : "measurement"; }
const char* to_string(VelocityFilter f) { return f == VelocityFilter::digital ? "digital" : "analog"; }
const char* to_string(ReferenceType r) {
  switch (r) {
    case ReferenceType::step: return "step";
    case ReferenceType::smooth_step: return "smooth_step";
    case ReferenceType::sine: return "sine";
    case ReferenceType::chirp: return "chirp";
    case ReferenceType::min_jerk: return "min_jerk";
  }
  return "?";
}
const char* to_string(JitterDistribution j) {
  switch (j) {
    case JitterDistribution::uniform: return "uniform";
    case JitterDistribution::normal: return "normal";
    case JitterDistribution::exponential: return "exponential";
  }
  return "?";
}
const char* to_string(LossModel l) { return l == LossModel::bernoulli ? "bernoulli" : "gilbert_elliott"; }
const char* to_string(LockstepQos q) { return q == LockstepQos::best_effort ? "best_effort" : "reliable"; }
const char* to_string(LatePolicy p) { return p == LatePolicy::apply_late ? "apply_late" : "hold_previous"; }

}  // namespace doblab
