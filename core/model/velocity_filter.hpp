// Digital first-order velocity filter g_v/(s + g_v), backward Euler on the samples:
//   v_f[k] = (v_f[k−1] + g_v·T_s·v[k]) / (1 + g_v·T_s),   v_f[−1] = 0
//   i.e. V_f(z)/V(z) = g_v·T_s·z / ((1 + g_v·T_s)·z − 1)
#pragma once

namespace doblab {

// Where the first-order velocity filter g_v/(s+g_v) is discretised (docs/design.md §2):
// `digital`: backward Euler on the velocity samples, in the controller;
// `analog`: the continuous filter acting on the true velocity, sampled exactly, in the plant.
enum class VelocityFilter { digital, analog };

struct VelocityFilterState {
  double v_filtered = 0.0;
};

inline double velocity_filter_step(double gv_ts, VelocityFilterState& s, double v) {
  s.v_filtered = (s.v_filtered + gv_ts * v) / (1.0 + gv_ts);
  return s.v_filtered;
}

}  // namespace doblab
