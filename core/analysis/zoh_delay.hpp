// Exact zero-order-hold discretisation of ẋ = A·x + B·u with an input delay δ = (d + f)·T_s,
// d whole samples, 0 ≤ f < 1 (the modified z-transform, as an augmented state):
// on [t_k, t_k+1) the plant applies the command u[k−d−1] for f·T_s, then u[k−d] for (1−f)·T_s:
//   x[k+1] = Φ(T_s)·x[k] + Γ_old·u[k−d−1] + Γ_new·u[k−d]
//   Φ(h) = e^{A·h},  Γ(h) = ∫_0^h e^{A·σ} dσ · B     ([Φ Γ; 0 1] = exp([A B; 0 0]·h))
//   Γ_new = Γ((1−f)·T_s),  Γ_old = Φ((1−f)·T_s)·Γ(f·T_s);   f = 0: Γ_old = 0, Γ_new = Γ(T_s).
// This is exactly what CommandTimeline + ServoPlant do: the command answering state k takes
// effect at t_{k+d} + f·T_s.
#pragma once

#include <Eigen/Dense>

namespace doblab::analysis {

// A loop delay in samples split as CommandTimeline::add_delayed does: d = ⌊δ⌋, f = δ − d.
struct SampleDelay {
  int whole = 0;
  double fraction = 0.0;
  static SampleDelay from_samples(double delay_samples);
  double total() const { return whole + fraction; }
  bool operator==(const SampleDelay&) const = default;
};

struct DelayedZoh {
  Eigen::MatrixXd phi;        // Φ(T_s)
  Eigen::VectorXd gamma_new;  // applied to u[k−d]
  Eigen::VectorXd gamma_old;  // applied to u[k−d−1] (zero when f = 0)
  SampleDelay delay;
};

// exp([A B; 0 0]·h) split into Φ(h), Γ(h).
void zoh_matrices(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double h, Eigen::MatrixXd& phi,
                  Eigen::VectorXd& gamma);

DelayedZoh discretise_with_delay(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double sample_time,
                                 double delay_samples);

}  // namespace doblab::analysis
