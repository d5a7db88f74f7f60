#include "core/analysis/zoh_delay.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

namespace doblab::analysis {

SampleDelay SampleDelay::from_samples(double delay_samples) {
  const double whole = std::floor(delay_samples);
  return SampleDelay{static_cast<int>(whole), delay_samples - whole};
}

void zoh_matrices(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double h, Eigen::MatrixXd& phi,
                  Eigen::VectorXd& gamma) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n + 1, n + 1);
  m.topLeftCorner(n, n) = a * h;
  m.topRightCorner(n, 1) = b * h;
  const Eigen::MatrixXd e = m.exp();
  phi = e.topLeftCorner(n, n);
  gamma = e.topRightCorner(n, 1);
}

DelayedZoh discretise_with_delay(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double sample_time,
                                 double delay_samples) {
  DelayedZoh z;
  z.delay = SampleDelay::from_samples(delay_samples);
  const double f = z.delay.fraction;
  zoh_matrices(a, b, sample_time, z.phi, z.gamma_new);
  z.gamma_old = Eigen::VectorXd::Zero(a.rows());
  if (f > 0.0) {
    Eigen::MatrixXd phi_late;
    Eigen::VectorXd gamma_late;
    Eigen::MatrixXd phi_early;
    Eigen::VectorXd gamma_early;
    zoh_matrices(a, b, (1.0 - f) * sample_time, phi_late, gamma_late);
    zoh_matrices(a, b, f * sample_time, phi_early, gamma_early);
    z.gamma_new = gamma_late;
    z.gamma_old = phi_late * gamma_early;
  }
  return z;
}

}  // namespace doblab::analysis
