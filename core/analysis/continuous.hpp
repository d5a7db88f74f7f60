// Continuous-time counterparts (paper Eq. 1–6), no sampling and no delay, DOb `off` ⇔ g = 0:
//   ideal velocity:  L_i(s) = α·g/s,
//                    L_o(s) = α·(g·s² + (s + g)(K_D·s + K_P))/s³                     (Eq. 5)
//                    closed loop  s³ + α(g + K_D)s² + α(K_P + g·K_D)s + α·g·K_P
//                    Routh ⇔ Eq. 6: 1/α < 1 + g·K_D/K_P + K_D/g + K_D²/K_P
//   finite g_v:      L_i(s) = α·g·g_v/(s(s + g_v)),
//                    L_o(s) = α·(g_v·g·s² + (s + g_v)(s + g)(K_D·s + K_P))/(s³(s + g_v))
//                    closed loop  s³(s + g_v) + α(g_v·g·s² + (s + g_v)(s + g)(K_D·s + K_P))
//   S = 1/(1 + L), T = L/(1 + L); peaks over ω ∈ (0, ∞) including the limits at 0 and ∞.
#pragma once

#include <complex>
#include <optional>
#include <vector>

#include "core/analysis/frequency_response.hpp"
#include "core/analysis/loop_model.hpp"

namespace doblab::analysis::continuous {

struct ContinuousLoop {
  double alpha = 1.0;
  double g = 1000.0;  // 0 for the DOb `off`
  double kp = 1000.0;
  double kd = 25.0;
  std::optional<double> gv;  // finite velocity bandwidth (either discretisation maps to it)
  static ContinuousLoop from(const LoopParams& p);
};

std::complex<double> inner_loop_gain(const ContinuousLoop& c, double omega);
std::complex<double> outer_loop_gain(const ContinuousLoop& c, double omega);
// Characteristic polynomial, highest power first.
std::vector<double> characteristic_polynomial(const ContinuousLoop& c);
std::vector<std::complex<double>> polynomial_roots(const std::vector<double>& coefficients);
std::vector<std::complex<double>> poles(const ContinuousLoop& c);
bool stable(const ContinuousLoop& c);  // every pole with Re < 0
// Eq. 6 (Routh condition of the ideal-velocity loop).
bool eq6_holds(const ContinuousLoop& c);

struct ContinuousPeaks {
  Peak inner_s;  // .theta holds ω in rad/s here
  Peak inner_t;
  Peak outer_s;
};
ContinuousPeaks peaks(const ContinuousLoop& c);
// Log grid of ω (rad/s) covering the loop's corner frequencies by 4 decades either side.
std::vector<double> omega_grid(const ContinuousLoop& c, int points = 800);

}  // namespace doblab::analysis::continuous
