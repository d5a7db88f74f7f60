// Disturbance torque acting on the servo (DESIGN.md §2):
//   τ_dis(t, q̇) = load(t) + F_c·tanh(q̇/v_s) + b·q̇
//   load(t)     = Σ_i τ_i·[t ≥ t_i] + A·sin(2π f t)
// Load steps are discontinuities: the plant integrates up to each t_i and restarts there.
#pragma once

#include "core/scenario.hpp"

namespace doblab {

// Σ of the load steps switched on at or before t.
double step_load(const DisturbanceParams& d, double t);
double sine_load(const DisturbanceParams& d, double t);
double friction_torque(const Friction& f, double qdot);
double disturbance_torque(const DisturbanceParams& d, double t, double qdot);

}  // namespace doblab
