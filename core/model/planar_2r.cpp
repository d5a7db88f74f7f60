#include "core/model/planar_2r.hpp"

#include <cmath>

namespace doblab {

Planar2r::Planar2r(const Planar2rParams& p) : p_(p) { update_terms(); }

void Planar2r::set_payload(double mass) {
  p_.payload = mass;
  update_terms();
}

void Planar2r::update_terms() {
  const ArmLink& l1 = p_.links[0];
  const ArmLink& l2 = p_.links[1];
  const double mp = p_.payload;
  a1_ = l1.inertia + l1.mass * l1.com * l1.com + l2.inertia + l2.mass * (l1.length * l1.length + l2.com * l2.com) +
        mp * (l1.length * l1.length + l2.length * l2.length);
  a2_ = l2.mass * l1.length * l2.com + mp * l1.length * l2.length;
  a3_ = l2.inertia + l2.mass * l2.com * l2.com + mp * l2.length * l2.length;
  b1_ = l1.mass * l1.com + l2.mass * l1.length + mp * l1.length;
  b2_ = l2.mass * l2.com + mp * l2.length;
}

Eigen::Matrix2d Planar2r::mass(const Eigen::Vector2d& q) const {
  const double c2 = std::cos(q(1));
  Eigen::Matrix2d m;
  m << a1_ + 2.0 * a2_ * c2 + p_.rotor[0], a3_ + a2_ * c2, a3_ + a2_ * c2, a3_ + p_.rotor[1];
  return m;
}

Eigen::Vector2d Planar2r::coriolis(const Eigen::Vector2d& q, const Eigen::Vector2d& qdot) const {
  const double s2 = std::sin(q(1));
  return {-a2_ * s2 * (2.0 * qdot(0) * qdot(1) + qdot(1) * qdot(1)), a2_ * s2 * qdot(0) * qdot(0)};
}

Eigen::Vector2d Planar2r::gravity(const Eigen::Vector2d& q) const {
  const double g = p_.gravity;
  const double c12 = std::cos(q(0) + q(1));
  return {b1_ * g * std::cos(q(0)) + b2_ * g * c12, b2_ * g * c12};
}

Eigen::Vector2d Planar2r::acceleration(const Eigen::Vector2d& q, const Eigen::Vector2d& qdot,
                                       const Eigen::Vector2d& tau) const {
  const Eigen::Matrix2d m = mass(q);
  const Eigen::Vector2d r = tau - coriolis(q, qdot) - gravity(q);
  // 2×2 inverse in closed form: M is symmetric positive definite (the config checks it).
  const double det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  return {(m(1, 1) * r(0) - m(0, 1) * r(1)) / det, (m(0, 0) * r(1) - m(1, 0) * r(0)) / det};
}

double Planar2r::energy(const ArmState& s) const {
  const double kinetic = 0.5 * s.qdot.dot(mass(s.q) * s.qdot);
  return kinetic + b1_ * p_.gravity * std::sin(s.q(0)) + b2_ * p_.gravity * std::sin(s.q(0) + s.q(1));
}

std::pair<double, double> Planar2r::diagonal_range(int joint) const {
  if (joint == 0) return {a1_ - 2.0 * std::abs(a2_) + p_.rotor[0], a1_ + 2.0 * std::abs(a2_) + p_.rotor[0]};
  return {a3_ + p_.rotor[1], a3_ + p_.rotor[1]};
}

}  // namespace doblab
