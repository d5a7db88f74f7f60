// The dominant closed-loop mode in the terms an engineer reads a step response in.
// For the pole p of largest modulus (z-plane, sample time T_s), its s-plane image s = ln(p)/T_s:
//   growth rate per sample  σ = ln|p|            (the observed envelope rate compares with it)
//   ω_n = |s|,  ζ = −Re(s)/|s|                   (a negative real p maps to Im s = π/T_s)
//   time constant τ = T_s/|ln|p||                 (e-folding time, decay or growth)
//   samples to change by a factor F: ln F/|ln|p||  (e.g. F = 10: what a run must last to show
//                                                   a predicted instability grow 10×)
#pragma once

#include <optional>
#include <vector>

#include "core/analysis/loop_model.hpp"

namespace doblab::analysis {

struct DominantMode {
  Pole pole{0.0, 0.0};
  double modulus = 0.0;
  double growth_rate = 0.0;  // ln|p| per sample (−inf for a dead-beat loop)
  double zeta = 1.0;
  double omega_n = 0.0;                 // rad/s
  std::optional<double> time_constant;  // s; nullopt when |p| = 1 or p = 0
  // Samples for the mode to change by `factor` (> 1); nullopt when it never does (|p| = 1).
  std::optional<double> samples_to_change(double factor) const;
};

// Of the largest-modulus pole (the one with Im ≥ 0 of a conjugate pair).
DominantMode dominant_mode(const std::vector<Pole>& poles, double sample_time);

}  // namespace doblab::analysis
