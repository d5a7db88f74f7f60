#include "core/analysis/dominant_mode.hpp"

#include <cmath>
#include <limits>

namespace doblab::analysis {

std::optional<double> DominantMode::samples_to_change(double factor) const {
  if (!(std::abs(growth_rate) > 0.0) || !std::isfinite(growth_rate)) return std::nullopt;
  return std::log(factor) / std::abs(growth_rate);
}

DominantMode dominant_mode(const std::vector<Pole>& poles, double ts) {
  DominantMode m;
  if (poles.empty()) {
    m.growth_rate = -std::numeric_limits<double>::infinity();
    return m;
  }
  Pole best = poles.front();
  for (const Pole& p : poles) {
    const double a = std::abs(p), b = std::abs(best);
    if (a > b * (1 + 1e-12) || (std::abs(a - b) <= 1e-12 * b && p.imag() > best.imag())) best = p;
  }
  m.pole = best;
  m.modulus = std::abs(best);
  m.growth_rate = std::log(m.modulus);
  const std::complex<double> s = std::log(best) / ts;  // principal branch: Im s ∈ (−π, π]/T_s
  m.omega_n = std::abs(s);
  m.zeta = m.omega_n > 0 ? -s.real() / m.omega_n : 1.0;
  if (std::abs(m.growth_rate) > 0.0 && std::isfinite(m.growth_rate)) m.time_constant = ts / std::abs(m.growth_rate);
  return m;
}

}  // namespace doblab::analysis
