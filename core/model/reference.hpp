// Position references q_ref(t), evaluated at the sample instants t_k.
//   step:        A·[t ≥ t0]
//   smooth_step: A·(10s³ − 15s⁴ + 6s⁵), s = clamp((t − t0)/T_r, 0, 1)  (zero velocity and
//                acceleration at both ends)
//   sine:        A·sin(2π f t)
//   chirp:       A·sin(2π(f0·τ + (f1 − f0)·τ²/(2T))), τ = t − t0 ∈ [0, T]; phase-continuous
//                sine at f1 after T, 0 before t0
#pragma once

#include "core/scenario.hpp"

namespace doblab {

double reference_at(const ReferenceParams& ref, double t);

}  // namespace doblab
