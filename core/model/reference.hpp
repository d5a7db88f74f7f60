// Position references q_ref(t), evaluated at the sample instants t_k.
//   step:        A·[t ≥ t0]
//   smooth_step: A·(10s³ − 15s⁴ + 6s⁵), s = clamp((t − t0)/T_r, 0, 1)  (zero velocity and
//                acceleration at both ends)
//   sine:        A·sin(2π f t)
//   chirp:       A·sin(2π(f0·τ + (f1 − f0)·τ²/(2T))), τ = t − t0 ∈ [0, T]; phase-continuous
//                sine at f1 after T, 0 before t0
//   min_jerk:    through waypoints (t_i, p_i), t_i increasing: on [t_i, t_i+1]
//                p_i + (p_i+1 − p_i)·(10s³ − 15s⁴ + 6s⁵), s = (t − t_i)/(t_i+1 − t_i) (the quintic with
//                zero velocity and acceleration at each waypoint); p_0 before t_0, the last p after
#pragma once

#include <vector>

namespace doblab {

enum class ReferenceType { step, smooth_step, sine, chirp, min_jerk };

struct Waypoint {
  double time = 0.0;      // s
  double position = 0.0;  // rad
};

struct ReferenceParams {
  ReferenceType type = ReferenceType::step;
  double amplitude = 1.0;  // rad
  double time = 0.0;       // s, start of step / smooth_step / chirp
  double frequency = 1.0;  // Hz (sine)
  double duration = 0.1;   // s (smooth_step rise time, chirp sweep time)
  double f0 = 0.1;         // Hz (chirp start)
  double f1 = 10.0;        // Hz (chirp end)
  std::vector<Waypoint> waypoints;  // min_jerk, times strictly increasing
};


double reference_at(const ReferenceParams& ref, double t);

}  // namespace doblab
