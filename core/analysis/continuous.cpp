#include "core/analysis/continuous.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/analysis/closed_forms.hpp"

namespace doblab::analysis::continuous {

namespace {
using Complex = std::complex<double>;

std::vector<double> multiply(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}

std::vector<double> add(std::vector<double> a, std::vector<double> b) {
  if (a.size() < b.size()) std::swap(a, b);
  const std::size_t off = a.size() - b.size();
  for (std::size_t i = 0; i < b.size(); ++i) a[off + i] += b[i];
  return a;
}
}  // namespace

ContinuousLoop ContinuousLoop::from(const LoopParams& p) {
  ContinuousLoop c;
  c.alpha = p.alpha;
  c.g = p.dob_variant == DobVariant::off ? 0.0 : p.dob_bandwidth;
  c.kp = p.kp;
  c.kd = p.kd;
  c.gv = p.velocity_bandwidth;
  return c;
}

Complex inner_loop_gain(const ContinuousLoop& c, double omega) {
  const Complex s(0.0, omega);
  if (c.gv) return c.alpha * c.g * *c.gv / (s * (s + *c.gv));
  return c.alpha * c.g / s;
}

Complex outer_loop_gain(const ContinuousLoop& c, double omega) {
  const Complex s(0.0, omega);
  const Complex pd = c.kd * s + c.kp;
  if (c.gv) {
    const double gv = *c.gv;
    return c.alpha * (gv * c.g * s * s + (s + gv) * (s + c.g) * pd) / (s * s * s * (s + gv));
  }
  return c.alpha * (c.g * s * s + (s + c.g) * pd) / (s * s * s);
}

std::vector<double> characteristic_polynomial(const ContinuousLoop& c) {
  const std::vector<double> pd{c.kd, c.kp};
  const std::vector<double> s_plus_g{1.0, c.g};
  if (c.gv) {
    const double gv = *c.gv;
    std::vector<double> den{1.0, gv, 0.0, 0.0, 0.0};  // s³(s + g_v)
    std::vector<double> num = add(std::vector<double>{gv * c.g, 0.0, 0.0},
                                  multiply(multiply(std::vector<double>{1.0, gv}, s_plus_g), pd));
    for (double& v : num) v *= c.alpha;
    return add(den, num);
  }
  std::vector<double> num = add(std::vector<double>{c.g, 0.0, 0.0}, multiply(s_plus_g, pd));
  for (double& v : num) v *= c.alpha;
  return add(std::vector<double>{1.0, 0.0, 0.0, 0.0}, num);
}

std::vector<Complex> polynomial_roots(const std::vector<double>& coefficients) {
  std::vector<double> p = coefficients;
  while (!p.empty() && p.front() == 0.0) p.erase(p.begin());
  const int n = static_cast<int>(p.size()) - 1;
  std::vector<Complex> roots;
  if (n < 1) return roots;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) companion(0, i) = -p[static_cast<std::size_t>(i + 1)] / p[0];
  for (int i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(companion, false);
  for (Eigen::Index i = 0; i < n; ++i) roots.push_back(es.eigenvalues()(i));
  std::sort(roots.begin(), roots.end(), [](const Complex& a, const Complex& b) { return a.real() > b.real(); });
  return roots;
}

std::vector<Complex> poles(const ContinuousLoop& c) { return polynomial_roots(characteristic_polynomial(c)); }

bool stable(const ContinuousLoop& c) {
  const auto r = poles(c);
  double scale = 0.0;
  for (const auto& z : r) scale = std::max(scale, std::abs(z));
  for (const auto& z : r) {
    if (z.real() >= -1e-12 * scale) return false;
  }
  return true;
}

bool eq6_holds(const ContinuousLoop& c) {
  if (c.g == 0.0) return c.alpha > 0.0 && c.kp > 0.0 && c.kd > 0.0;  // s² + αK_D s + αK_P
  return closed_form::eq6_holds(c.alpha, c.g, c.kp, c.kd);
}

std::vector<double> omega_grid(const ContinuousLoop& c, int points) {
  double lo = std::min({c.g > 0 ? c.g : 1e9, c.kd > 0 ? c.kd : 1e9, c.kd > 0 ? c.kp / c.kd : 1e9});
  double hi = std::max({c.alpha * c.g, c.g, c.kd, c.alpha * c.kd, c.gv.value_or(0.0)});
  if (!(lo < 1e9)) lo = 1.0;
  if (!(hi > 0)) hi = 1.0;
  lo *= 1e-4;
  hi *= 1e4;
  std::vector<double> g(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) g[static_cast<std::size_t>(i)] = lo * std::pow(hi / lo, double(i) / (points - 1));
  return g;
}

ContinuousPeaks peaks(const ContinuousLoop& c) {
  const auto grid = omega_grid(c);
  ContinuousPeaks p;
  p.inner_s = find_peak([&](double w) { return 1.0 / std::abs(1.0 + inner_loop_gain(c, w)); }, grid);
  p.inner_t = find_peak(
      [&](double w) {
        const Complex l = inner_loop_gain(c, w);
        return std::abs(l / (1.0 + l));
      },
      grid);
  p.outer_s = find_peak([&](double w) { return 1.0 / std::abs(1.0 + outer_loop_gain(c, w)); }, grid);
  // Limits: S_i(∞) = 1, T_i(0) = 1 (g > 0), S_o(∞) = 1.
  if (p.inner_s.value < 1.0) p.inner_s = Peak{1.0, INFINITY};
  if (c.g > 0 && p.inner_t.value < 1.0) p.inner_t = Peak{1.0, 0.0};
  if (p.outer_s.value < 1.0) p.outer_s = Peak{1.0, INFINITY};
  return p;
}

}  // namespace doblab::analysis::continuous
