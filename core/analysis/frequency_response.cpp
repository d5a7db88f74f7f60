#include "core/analysis/frequency_response.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/analysis/delayed_loop.hpp"

namespace doblab::analysis {

namespace {
using Complex = std::complex<double>;

double golden_max(const std::function<double(double)>& f, double lo, double hi, double& arg) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo;
  double b = hi;
  double c = b - r * (b - a);
  double d = a + r * (b - a);
  double fc = f(c);
  double fd = f(d);
  for (int i = 0; i < 100 && (b - a) > 1e-15 * std::max(1.0, std::abs(b)); ++i) {
    if (fc > fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - r * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + r * (b - a);
      fd = f(d);
    }
  }
  arg = fc > fd ? c : d;
  return std::max(fc, fd);
}

// Root of g on [a, b] with a sign change, by bisection to machine precision.
double bisect_root(const std::function<double(double)>& g, double a, double b) {
  double ga = g(a);
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    if (m <= a || m >= b) break;
    const double gm = g(m);
    if ((gm < 0) == (ga < 0)) {
      a = m;
      ga = gm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

double wrap_degrees(double deg) {
  while (deg > 180.0) deg -= 360.0;
  while (deg <= -180.0) deg += 360.0;
  return deg;
}

}  // namespace

Complex frequency_response(const DiscreteSystem& sys, double theta) {
  const Eigen::Index n = sys.A.rows();
  const Complex z = std::polar(1.0, theta);
  Eigen::MatrixXcd m = -sys.A.cast<Complex>();
  m.diagonal().array() += z;
  const Eigen::VectorXcd x = m.partialPivLu().solve(sys.B.cast<Complex>());
  Complex h = sys.D;
  for (Eigen::Index i = 0; i < n; ++i) h += sys.C(i) * x(i);
  return h;
}

Response loop_gain(const DiscreteSystem& open_loop) {
  return [sys = open_loop](double theta) { return -frequency_response(sys, theta); };
}

Response loop_gain(const LoopParams& p, LoopBreak brk, const PlantModel& plant) {
  if (structured(plant)) {
    return [sys = compose_delayed(p, brk, plant)](double theta) { return -frequency_response(sys, theta); };
  }
  return loop_gain(compose_loop(p, brk, plant));
}

std::vector<double> frequency_grid(double theta_min, int log_points, int linear_points) {
  std::vector<double> g;
  g.reserve(static_cast<std::size_t>(log_points + linear_points + 1));
  const double l0 = std::log(theta_min);
  const double l1 = std::log(std::numbers::pi);
  for (int i = 0; i < log_points; ++i) g.push_back(std::exp(l0 + (l1 - l0) * i / (log_points - 1)));
  for (int i = 1; i <= linear_points; ++i) {
    const double t = std::numbers::pi * i / linear_points;
    if (t > theta_min) g.push_back(t);
  }
  g.push_back(std::numbers::pi);
  std::sort(g.begin(), g.end());
  g.erase(std::unique(g.begin(), g.end(), [](double a, double b) { return std::abs(a - b) < 1e-15 * b; }), g.end());
  g.back() = std::numbers::pi;
  return g;
}

Peak find_peak(const std::function<double(double)>& magnitude, const std::vector<double>& grid) {
  const std::size_t n = grid.size();
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = magnitude(grid[i]);
  Peak best{v[0], grid[0]};
  for (std::size_t i = 0; i < n; ++i) {
    const bool left = i == 0 || v[i] >= v[i - 1];
    const bool right = i + 1 == n || v[i] >= v[i + 1];
    if (!(left && right)) continue;
    Peak p{v[i], grid[i]};
    // A refined point replaces the grid point only when it is higher by more than rounding (a
    // maximum at θ = π is flat to first order, so its argument would drift by ~√ε otherwise).
    const double ties = 1.0 + 8.0 * std::numeric_limits<double>::epsilon();
    if (i > 0 && i + 1 < n) {
      double arg = grid[i];
      const double refined = golden_max(magnitude, grid[i - 1], grid[i + 1], arg);
      if (refined > p.value * ties) p = Peak{refined, arg};
    } else if (i + 1 == n && n > 1) {
      double arg = grid[i];
      const double refined = golden_max(magnitude, grid[i - 1], grid[i], arg);
      if (refined > p.value * ties) p = Peak{refined, arg};
    }
    if (p.value > best.value) best = p;
  }
  return best;
}

Peak sensitivity_peak(const Response& loop, const std::vector<double>& grid) {
  return find_peak([&](double t) { return 1.0 / std::abs(1.0 + loop(t)); }, grid);
}

Peak complementary_peak(const Response& loop, const std::vector<double>& grid) {
  return find_peak(
      [&](double t) {
        const Complex l = loop(t);
        return std::abs(l / (1.0 + l));
      },
      grid);
}

Margins loop_margins(const Response& loop, const std::vector<double>& grid) {
  Margins m;
  const std::size_t n = grid.size();
  std::vector<Complex> l(n);
  for (std::size_t i = 0; i < n; ++i) l[i] = loop(grid[i]);

  // Phase crossovers: Im L = 0 with Re L < 0; θ = π is one whenever Re L(−1) < 0.
  std::vector<std::pair<double, double>> phase_crossings;  // (θ, k = 1/|L|)
  const bool nyquist_real = std::abs(l[n - 1].imag()) <= 1e-9 * std::abs(l[n - 1]);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (i + 2 == n && nyquist_real) break;
    if ((l[i].imag() < 0) == (l[i + 1].imag() < 0)) continue;
    const double t = bisect_root([&](double th) { return loop(th).imag(); }, grid[i], grid[i + 1]);
    const Complex lt = loop(t);
    if (lt.real() < 0) phase_crossings.emplace_back(t, 1.0 / std::abs(lt));
  }
  if (nyquist_real && l[n - 1].real() < 0) phase_crossings.emplace_back(grid[n - 1], 1.0 / std::abs(l[n - 1]));
  for (const auto& [t, k] : phase_crossings) {
    if (k > 1.0 && (!m.gain_margin || k < *m.gain_margin)) {
      m.gain_margin = k;
      m.gain_margin_theta = t;
    }
    if (k < 1.0 && (!m.gain_margin_lower || k > *m.gain_margin_lower)) {
      m.gain_margin_lower = k;
      m.gain_margin_lower_theta = t;
    }
  }

  // Gain crossovers |L| = 1.
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double a = std::abs(l[i]) - 1.0;
    const double b = std::abs(l[i + 1]) - 1.0;
    if ((a < 0) == (b < 0)) continue;
    const double t = bisect_root([&](double th) { return std::abs(loop(th)) - 1.0; }, grid[i], grid[i + 1]);
    const double pm = wrap_degrees(180.0 + std::arg(loop(t)) * 180.0 / std::numbers::pi);
    if (!m.phase_margin_deg || pm < *m.phase_margin_deg) {
      m.phase_margin_deg = pm;
      m.phase_margin_theta = t;
    }
    const double dm = pm > 0 ? pm * std::numbers::pi / 180.0 / t : 0.0;
    if (!m.delay_margin_samples || dm < *m.delay_margin_samples) m.delay_margin_samples = dm;
  }
  return m;
}

double bode_integral(const Response& loop) {
  // 8-point Gauss–Legendre nodes/weights on [−1, 1].
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                              0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  auto integrand = [&](double t) { return std::log(1.0 / std::abs(1.0 + loop(t))); };
  auto gauss = [&](double a, double b) {
    const double h = 0.5 * (b - a);
    const double c = 0.5 * (a + b);
    double s = 0.0;
    for (int i = 0; i < 8; ++i) s += w[i] * integrand(c + h * x[i]);
    return s * h;
  };
  double sum = 0.0;
  const double split = std::numbers::pi / 64.0;
  const int uniform = 256;
  for (int i = 0; i < uniform; ++i) {
    sum += gauss(split + (std::numbers::pi - split) * i / uniform, split + (std::numbers::pi - split) * (i + 1) / uniform);
  }
  double hi = split;
  for (int k = 0; k < 50; ++k) {
    const double lo = hi * 0.5;
    sum += gauss(lo, hi);
    hi = lo;
  }
  return 2.0 * sum;
}

}  // namespace doblab::analysis
