// Disturbance torque acting on the servo (docs/design.md §2):
//   τ_dis(t, q̇) = load(t) + F_c·tanh(q̇/v_s) + b·q̇
//   load(t)     = Σ_i τ_i·[t ≥ t_i] + A·sin(2π f t) + τ_ms(t)
// Load steps are discontinuities: the plant integrates up to each t_i and restarts there.
// τ_ms, the multisine (scenario.hpp: MultisineLoad), is held on each sample interval
// [t_j, t_j+1), j = ⌊t/T_s + 1e-9⌋, so it changes only at sample instants (piece boundaries):
//   τ_ms(t) = A·Σ_m cos(2π·m·(j mod N)/N + φ_m)  for t_j ≥ start, else 0.
#pragma once

#include <cstdint>
#include <vector>

#include "core/scenario.hpp"

namespace doblab {

// Σ of the load steps switched on at or before t.
double step_load(const DisturbanceParams& d, double t);
double sine_load(const DisturbanceParams& d, double t);
// Value of the multisine on the sample interval that contains t (0 when off or before start).
double multisine_load(const MultisineLoad& m, double t);
// The same on sample j (t_j = j·T_s).
double multisine_sample(const MultisineLoad& m, std::int64_t j);
// Schroeder phases φ_i = −π·i(i−1)/K, i = 1..K (K = harmonics.size()); 0 for a tone at Nyquist.
// `count` distinct harmonics, as log-spaced as integers allow, from 1 to `nyquist` (both included
// when count ≥ 2); count is clipped to nyquist.
std::vector<int> log_spaced_harmonics(int count, std::int64_t nyquist);
std::vector<double> multisine_phases(const std::vector<int>& harmonics, std::int64_t period_samples, bool schroeder);
double friction_torque(const Friction& f, double qdot);
double disturbance_torque(const DisturbanceParams& d, double t, double qdot);

}  // namespace doblab
