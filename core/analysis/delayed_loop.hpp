// The loop with its pure delay kept structural. A loop delay of d whole samples
// (+ a fraction f) is a chain of d + ⌈f⌉ shift states; instead of carrying them as a dense
// augmented matrix, the loop is split into its small core (plant + controller, m ≤ 7 states) and
// the delay, which enters as an analytic factor z^−d:
//
//   core        x[k+1] = A0·x[k] + b0·w[k] + Γ_new·c[k−d] + Γ_old·c[k−d−1]      (plant rows only)
//   command     c[k] = cmd·x[k] + cmd_w·w[k]
//   output      y[k] = C·x[k] + D·w[k]
//   ⇒ M(z) = zI − A0 − E(z)·cmd,  E(z) = Γ_new·z^−d + Γ_old·z^−d−1
//     H(z) = C·M(z)⁻¹·(b0 + E(z)·cmd_w) + D                      (frequency response, O(m³))
//     P(z) = z^{d+⌈f⌉}·det M(z)  = det(zI − A_dense)              (closed-loop characteristic
//                                                                  polynomial, degree m + d + ⌈f⌉)
// This is the Schur complement of the dense composition (compose_loop) on its delay block, so
// both give the same poles and responses (tested to 1e-9 for d ≤ 5, and for d = 10, 20).
//   stability   zeros of P inside |z| < r = 1 − kStabilityTolerance counted by the argument
//               principle: #inside = d + ⌈f⌉ + wind(det M) on |z| = r, from θ ∈ [0, π] (real
//               coefficients), 4·deg P base points, every step whose phase change exceeds π/3
//               bisected (a zero near the contour turns the phase by ≈ π over a tiny arc);
//               O(deg P) determinants of m×m per test instead of an O(N³) eigenproblem.
//   poles       P's coefficients by the inverse DFT of P at deg P + 1 roots of unity (where
//               z^−d is exact and nothing overflows), roots by Aberth–Ehrlich: O(N²) per sweep.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "core/analysis/loop_model.hpp"

namespace doblab::analysis {

// The core (plant + controller + position delay states) is a small stack matrix: at most this
// many states (plant ≤ 3 + controller ≤ 5 + position delay ≤ 8); a longer position delay keeps
// the loop dense (structured() in loop_model.cpp).
constexpr int kMaxStructuralCore = 16;

struct DelayedLoop {
  Eigen::MatrixXd a0;
  Eigen::VectorXd b0;
  Eigen::RowVectorXd c;
  double d = 0.0;
  Eigen::RowVectorXd cmd;
  double cmd_w = 0.0;
  Eigen::VectorXd gamma_new;
  Eigen::VectorXd gamma_old;
  int whole = 0;       // d
  bool split = false;  // f > 0
  double sample_time = 1e-3;
  int core_size() const { return static_cast<int>(a0.rows()); }
  int delay_states() const { return whole + (split ? 1 : 0); }
  int degree() const { return core_size() + delay_states(); }
};

// The same loops as compose_loop (loop_model.hpp), delay kept structural.
DelayedLoop compose_delayed(const LoopParams& p, LoopBreak brk, const PlantModel& plant);

// det M(z) (the characteristic function without the z^{d+⌈f⌉} factor).
std::complex<double> characteristic(const DelayedLoop& sys, std::complex<double> z);
std::complex<double> frequency_response(const DelayedLoop& sys, double theta);

// Number of zeros of P strictly inside |z| < radius; −1 when a zero lies on the contour (to
// rounding), which callers treat as not stable.
int zeros_inside(const DelayedLoop& sys, double radius);
// The same count, faster for long delays: det M = a·(1 − z^−d·h) with a, h independent of d, so
// the contour is sampled finely (π/(4(d+1))) only where |z^−d·h| may reach 1 (below the loop's
// gain crossover) and with 256 steps elsewhere. Used by is_stable.
int zeros_inside_factored(const DelayedLoop& sys, double radius);
bool is_stable(const DelayedLoop& sys);  // every zero of P inside 1 − kStabilityTolerance

// Coefficients of P, lowest degree first (size degree() + 1), and its roots (|p| > 1e-9, sorted
// as significant_poles does).
std::vector<double> characteristic_polynomial(const DelayedLoop& sys);
std::vector<Pole> polynomial_roots(std::vector<double> coefficients);
std::vector<Pole> delayed_poles(const DelayedLoop& sys);

}  // namespace doblab::analysis
