// Disturbance observer (docs/design.md §2). Raw estimate w[k] = K_τn·I − J_mn·(v[k] − v[k−1])/T_s,
// low-pass Q(z) = g·T_s·z/((1 + g·T_s)·z − 1)  ⇔  τ̂[k] = (τ̂[k−1] + g·T_s·w[k])/(1 + g·T_s).
//
// variant paper: w[k] uses the I[k] being computed, I[k] = (J_mn·q̈_des[k] + τ̂[k])/K_τn. Solving
//   that algebraic loop exactly gives
//     τ̂[k] = τ̂[k−1] + g·J_mn·(T_s·q̈_des[k] − (v[k] − v[k−1]))
//   and the inner loop of Eq. 7: L_i(z) = α·g·T_s/(z − 1).
// variant time_aligned: w[k] uses the previous command I[k−1] (the usual causal code); then
//   L_i(z) = α·g·T_s/((1 + g·T_s)(z − 1)) — not Eq. 7.
// variant off: τ̂ ≡ 0.
// Initial memory: v[−1] = 0, τ̂[−1] = 0, I[−1] = 0.
#pragma once

namespace doblab {

enum class DobVariant { paper, time_aligned, off };


struct DobParams {
  DobVariant variant = DobVariant::paper;
  double bandwidth = 0.0;        // g, rad/s
  double nominal_inertia = 0.0;  // J_mn
  double nominal_torque_constant = 1.0;  // K_τn
  double sample_time = 1e-4;
};

struct DobState {
  double tau_hat = 0.0;
  double v_prev = 0.0;
  double current_prev = 0.0;  // I[k−1] as applied (saturated), for time_aligned
};

// τ̂[k] from the velocity sample v[k] and the PD output q̈_des[k]; call dob_remember_current after
// the command is final.
inline double dob_estimate(const DobParams& p, DobState& s, double v, double qdd_des) {
  const double dv = v - s.v_prev;
  s.v_prev = v;
  const double gts = p.bandwidth * p.sample_time;
  switch (p.variant) {
    case DobVariant::paper:
      s.tau_hat += p.bandwidth * p.nominal_inertia * (p.sample_time * qdd_des - dv);
      break;
    case DobVariant::time_aligned: {
      const double w = p.nominal_torque_constant * s.current_prev - p.nominal_inertia * dv / p.sample_time;
      s.tau_hat = (s.tau_hat + gts * w) / (1.0 + gts);
      break;
    }
    case DobVariant::off:
      s.tau_hat = 0.0;
      break;
  }
  return s.tau_hat;
}

inline void dob_remember_current(DobState& s, double current) { s.current_prev = current; }

}  // namespace doblab
