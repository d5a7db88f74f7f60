#include "core/loop/controller.hpp"

#include <algorithm>

#include "core/model/reference.hpp"

namespace doblab {

ControllerConfig ControllerConfig::from(const Scenario& s) {
  ControllerConfig c;
  c.sample_time = s.sample_time;
  c.pd = PdGains{s.controller.kp, s.controller.kd, s.controller.derivative_on, s.sample_time};
  c.dob = DobParams{s.controller.dob_variant, s.controller.dob_bandwidth, s.controller.nominal_inertia,
                    s.controller.nominal_torque_constant, s.sample_time};
  c.reference = s.controller.reference;
  c.current_limit = s.plant.current_limit;
  if (s.plant.sensor.velocity_bandwidth && s.plant.sensor.velocity_filter == VelocityFilter::digital) {
    c.digital_gv_ts = *s.plant.sensor.velocity_bandwidth * s.sample_time;
  }
  return c;
}

ControllerOutput controller_step(const ControllerConfig& c, ControllerState& s, std::int64_t k, double q, double v) {
  ControllerOutput out;
  const double t_k = static_cast<double>(k) * c.sample_time;
  out.q_ref = reference_at(c.reference, t_k);
  const double v_used = c.digital_gv_ts > 0.0 ? velocity_filter_step(c.digital_gv_ts, s.velocity, v) : v;
  out.qdd_des = pd_step(c.pd, s.pd, out.q_ref, q);
  out.tau_hat = dob_estimate(c.dob, s.dob, v_used, out.qdd_des);
  double i = (c.dob.nominal_inertia * out.qdd_des + out.tau_hat) / c.dob.nominal_torque_constant;
  if (c.current_limit) i = std::clamp(i, -*c.current_limit, *c.current_limit);
  dob_remember_current(s.dob, i);
  out.current = i;
  return out;
}

}  // namespace doblab
