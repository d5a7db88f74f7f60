// Frequency responses of discrete systems on z = e^{jθ}, θ = ω·T_s ∈ (0, π]:
//   H(e^{jθ}) = C·(e^{jθ}·I − A)⁻¹·B + D,   loop gain L = −H (loop_model.hpp),
//   S = 1/(1 + L),  T = L/(1 + L).
// Peaks: a dense grid (log-spaced from θ_min plus uniform, π included) and golden-section
// refinement around every grid maximum. Margins (classical definitions on L):
//   phase crossover  Im L = 0, Re L < 0:  gain margin k = 1/|L| (upward: the smallest k > 1;
//                    downward: the largest k < 1 — the loop is conditionally stable);
//   gain crossover   |L| = 1:  PM = 180° + ∠L (wrapped to (−180°, 180°]), the smallest one;
//                    delay margin = PM[rad]/θ_c samples (the smallest over crossovers).
// Bode integral (Eq. 8): ∫_{−π}^{π} ln|S(e^{jθ})| dθ = 2·∫_0^π ln|S| dθ, Gauss–Legendre on a
// mesh graded towards θ = 0 (ln|S| ~ ln θ there).
#pragma once

#include <complex>
#include <functional>
#include <optional>
#include <vector>

#include "core/analysis/loop_model.hpp"

namespace doblab::analysis {

using Response = std::function<std::complex<double>(double theta)>;

std::complex<double> frequency_response(const DiscreteSystem& sys, double theta);
// L(e^{jθ}) = −H(e^{jθ}) of an open-loop system from compose_loop.
Response loop_gain(const DiscreteSystem& open_loop);
// The loop gain of a break, dense for short delays and structural (z^−d analytic, O(m³) per
// frequency) for long ones (loop_model.hpp: kDenseDelayStates).
Response loop_gain(const LoopParams& p, LoopBreak brk, const PlantModel& plant);

// Sorted θ grid in [theta_min, π]: `log_points` log-spaced plus `linear_points` uniform.
std::vector<double> frequency_grid(double theta_min, int log_points = 600, int linear_points = 600);

struct Peak {
  double value = 0.0;
  double theta = 0.0;  // ω·T_s where it occurs
};
Peak find_peak(const std::function<double(double)>& magnitude, const std::vector<double>& grid);

Peak sensitivity_peak(const Response& loop, const std::vector<double>& grid);
Peak complementary_peak(const Response& loop, const std::vector<double>& grid);

struct Margins {
  std::optional<double> gain_margin;        // upward factor; nullopt = no phase crossover above
  std::optional<double> gain_margin_theta;
  std::optional<double> gain_margin_lower;  // downward factor (< 1); nullopt = none
  std::optional<double> gain_margin_lower_theta;
  std::optional<double> phase_margin_deg;   // nullopt = |L| never crosses 1
  std::optional<double> phase_margin_theta;
  std::optional<double> delay_margin_samples;
};
Margins loop_margins(const Response& loop, const std::vector<double>& grid);

// 2·∫_0^π ln|S(e^{jθ})| dθ  (Eq. 8, the normalised range θ ∈ [−π, π]).
double bode_integral(const Response& loop);

}  // namespace doblab::analysis
