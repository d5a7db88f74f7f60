// The paper's closed forms, as corrected in docs/design.md §2 (paper DOb variant, ideal velocity,
// no delay), x = α·g·T_s. They cross-check the numerical path of loop_model/frequency_response.
//   Eq. 7   L_i(z) = x/(z − 1),  S_i(z) = (z − 1)/(z − (1 − x)),  T_i(z) = x/(z − (1 − x));
//           pole 1 − x: stable ⇔ 0 < x < 2, oscillatory ⇔ x > 1
//   Eq. 11  ‖S_i‖∞ = 2/|x − 2|            (at θ = π)
//   Eq. 12  ‖T_i‖∞ = max(1, x/|x − 2|)    (x/|x − 2| is |T_i| at θ = π; the peak only for x > 1)
//   Eq. 13  ‖S_i‖∞ ≤ 1/Γ_S ⇔ x ≤ 2(1 − Γ_S);  Eq. 14  ‖T_i‖∞ ≤ 1/Γ_T ⇔ x ≤ 2/(1 + Γ_T)
//   time_aligned DOb:  L_i(z) = x/((1 + g·T_s)(z − 1))
//   Eq. 15  L_o(z) = C(z)·C_i(z)·G_P(z),  C = K_P + K_D(z − 1)/(T_s z),
//           C_i = α((1 + gT_s)z − 1)/(z − (1 − x)),  G_P = T_s²/2·(z + 1)/(z − 1)²
//   Eq. 6   (continuous) stable ⇔ 1/α < 1 + g·K_D/K_P + K_D/g + K_D²/K_P
#pragma once

#include <complex>

namespace doblab::analysis::closed_form {

inline double inner_pole(double x) { return 1.0 - x; }
inline bool inner_stable(double x) { return x > 0.0 && x < 2.0; }
inline bool inner_oscillatory(double x) { return x > 1.0; }
inline double sensitivity_peak(double x) { return 2.0 / std::abs(x - 2.0); }
inline double complementary_peak(double x) { return x > 1.0 ? x / std::abs(x - 2.0) : 1.0; }
inline double eq13_x_max(double gamma_s) { return 2.0 * (1.0 - gamma_s); }
inline double eq14_x_max(double gamma_t) { return 2.0 / (1.0 + gamma_t); }

inline std::complex<double> inner_sensitivity(double x, std::complex<double> z) { return (z - 1.0) / (z - (1.0 - x)); }
inline std::complex<double> inner_complementary(double x, std::complex<double> z) { return x / (z - (1.0 - x)); }

inline std::complex<double> eq15_loop(double alpha, double g, double ts, double kp, double kd, std::complex<double> z) {
  const double x = alpha * g * ts;
  const std::complex<double> c = kp + kd * (z - 1.0) / (ts * z);
  const std::complex<double> ci = alpha * ((1.0 + g * ts) * z - 1.0) / (z - (1.0 - x));
  const std::complex<double> gp = ts * ts / 2.0 * (z + 1.0) / ((z - 1.0) * (z - 1.0));
  return c * ci * gp;
}

// Eq. 6 threshold: the loop is stable in continuous time iff α > eq6_alpha_min.
inline double eq6_alpha_min(double g, double kp, double kd) {
  return 1.0 / (1.0 + g * kd / kp + kd / g + kd * kd / kp);
}
inline bool eq6_holds(double alpha, double g, double kp, double kd) { return alpha > eq6_alpha_min(g, kp, kd); }

}  // namespace doblab::analysis::closed_form
