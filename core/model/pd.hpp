// Outer-loop PD, backward Euler (docs/design.md §2), e = q_ref − q:
//   derivative_on = error:        q̈_des[k] = K_P·e[k] + K_D·(e[k] − e[k−1])/T_s,   e[−1] = 0
//   derivative_on = measurement:  q̈_des[k] = K_P·e[k] − K_D·(q[k] − q[k−1])/T_s,   q[−1] = q[0]
// The error form is C(z) = K_P + K_D·(z − 1)/(T_s·z) of Eq. 15; the measurement form avoids the
// derivative kick on reference steps (q[−1] = q[0] so the first sample gives no kick either).
#pragma once

namespace doblab {

enum class DerivativeOn { error, measurement };


struct PdGains {
  double kp = 0.0;
  double kd = 0.0;
  DerivativeOn derivative_on = DerivativeOn::error;
  double sample_time = 1e-4;
};

struct PdState {
  double e_prev = 0.0;
  double q_prev = 0.0;
  bool started = false;
};

inline double pd_step(const PdGains& g, PdState& s, double q_ref, double q) {
  const double e = q_ref - q;
  double d = 0.0;
  if (g.derivative_on == DerivativeOn::error) {
    d = (e - s.e_prev) / g.sample_time;
  } else {
    d = s.started ? -(q - s.q_prev) / g.sample_time : 0.0;
  }
  s.e_prev = e;
  s.q_prev = q;
  s.started = true;
  return g.kp * e + g.kd * d;
}

}  // namespace doblab
