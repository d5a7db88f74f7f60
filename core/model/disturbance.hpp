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

namespace doblab {

struct LoadStep {
  double time = 0.0;    // s
  double torque = 0.0;  // N·m, added to the load from `time` on
};

struct SineLoad {
  double amplitude = 0.0;  // N·m
  double frequency = 0.0;  // Hz
};

// A multisine load for measuring sensitivities (analyze --measured, docs/analysis.md): tone m at
// m·f_0, each of amplitude A, held per sample (ZoH, like a load driven through an amplifier by
// the loop's clock), so the discrete loop sees exactly the sampled multisine:
//   τ_ms(t) = A·Σ_m cos(2π·m·(j mod N)/N + φ_m) on [t_j, t_j+1), t_j ≥ start; 0 before start,
//   N = 1/(f_0·T_s) samples per period, φ_m Schroeder phases (−π·i(i−1)/K for the i-th of K
//   tones) or 0; a tone at Nyquist (m = N/2) always has φ = 0.
struct MultisineLoad {
  double amplitude = 0.0;       // A, N·m per tone; 0 = off
  double base_frequency = 0.0;  // f_0, Hz (the period 1/f_0 is a whole number of samples)
  std::vector<int> harmonics;   // m, ascending, 1 ≤ m ≤ N/2
  double start = 0.0;           // s
  bool schroeder = true;        // phases: schroeder | zero
  // resolved by the config reader
  std::int64_t period_samples = 0;  // N
  double sample_time = 0.0;         // T_s
  std::vector<double> phases;       // φ_m, one per harmonic
  bool active() const { return amplitude != 0.0 && !harmonics.empty(); }
};

struct Friction {
  double coulomb = 0.0;           // F_c, N·m
  double coulomb_velocity = 0.01; // v_s in tanh(q̇/v_s), rad/s
  double viscous = 0.0;           // b, N·m·s/rad
};

struct DisturbanceParams {
  std::vector<LoadStep> load_steps;
  SineLoad sine;
  MultisineLoad multisine;
  Friction friction;
};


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
