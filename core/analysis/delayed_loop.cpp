#include "core/analysis/delayed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace doblab::analysis {

namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr int kMaxCore = kMaxStructuralCore;

// Dense m×m complex matrix on the stack (m ≤ kMaxCore), Gaussian elimination with partial
// pivoting: determinant and, optionally, the solution of M·x = rhs.
struct Small {
  int n = 0;
  Complex a[kMaxCore][kMaxCore];
};

inline double l1(const Complex& v) { return std::abs(v.real()) + std::abs(v.imag()); }
// Plain complex products/quotients (no NaN-recovery of the library's operator/, no hypot):
// the values here are finite and far from overflow.
inline Complex mul(const Complex& a, const Complex& b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}
inline Complex reciprocal(const Complex& a) {
  const double n = a.real() * a.real() + a.imag() * a.imag();
  return {a.real() / n, -a.imag() / n};
}

Complex eliminate(Small& m, Complex* rhs) {
  Complex det = 1.0;
  const int n = m.n;
  for (int k = 0; k < n; ++k) {
    int piv = k;
    double best = l1(m.a[k][k]);
    for (int i = k + 1; i < n; ++i) {
      const double v = l1(m.a[i][k]);
      if (v > best) {
        best = v;
        piv = i;
      }
    }
    if (best == 0.0) return 0.0;
    if (piv != k) {
      for (int j = 0; j < n; ++j) std::swap(m.a[k][j], m.a[piv][j]);
      if (rhs) std::swap(rhs[k], rhs[piv]);
      det = -det;
    }
    const Complex pivot = m.a[k][k];
    det = mul(det, pivot);
    const Complex inv = reciprocal(pivot);
    for (int i = k + 1; i < n; ++i) {
      const Complex f = mul(m.a[i][k], inv);
      if (f == 0.0) continue;
      for (int j = k + 1; j < n; ++j) m.a[i][j] -= mul(f, m.a[k][j]);
      if (rhs) rhs[i] -= mul(f, rhs[k]);
    }
  }
  if (rhs) {
    for (int i = n - 1; i >= 0; --i) {
      Complex s = rhs[i];
      for (int j = i + 1; j < n; ++j) s -= mul(m.a[i][j], rhs[j]);
      rhs[i] = mul(s, reciprocal(m.a[i][i]));
    }
  }
  return det;
}

// M(z) = zI − A0 − E(z)·cmd with z = ρ·e^{jθ}; E uses z^−d = ρ^−d·e^{−jdθ} exactly.
void build(const DelayedLoop& s, double rho, double theta, Small& m, Complex& e_new, Complex& e_old) {
  const int n = s.core_size();
  const Complex z = std::polar(rho, theta);
  const double d = s.whole;
  const double rho_d = rho == 1.0 ? 1.0 : std::pow(rho, -d);
  e_new = std::polar(rho_d, -d * theta);
  e_old = s.split ? std::polar(rho_d / rho, -(d + 1.0) * theta) : Complex(0.0);
  m.n = n;
  for (int i = 0; i < n; ++i) {
    const Complex ei = s.gamma_new(i) * e_new + s.gamma_old(i) * e_old;
    for (int j = 0; j < n; ++j) m.a[i][j] = Complex(-s.a0(i, j) - ei.real() * s.cmd(j), -ei.imag() * s.cmd(j));
    m.a[i][i] += z;
  }
}

Complex characteristic_polar(const DelayedLoop& s, double rho, double theta) {
  Small m;
  Complex e_new, e_old;
  build(s, rho, theta, m, e_new, e_old);
  return eliminate(m, nullptr);
}

// Phase change of q along [ta, tb], bisecting every step that turns by more than π/3.
// Sets `bad` when q vanishes or the turn cannot be resolved (a zero on the contour).
double phase_change(const DelayedLoop& s, double rho, double ta, Complex qa, double tb, Complex qb, int depth,
                    bool& bad) {
  const double step = std::arg(mul(qb, std::conj(qa)));
  if (std::abs(step) <= kPi / 3.0) return step;
  if (depth >= 64) {
    if (std::abs(step) > kPi / 2.0) bad = true;
    return step;
  }
  const double tm = 0.5 * (ta + tb);
  const Complex qm = characteristic_polar(s, rho, tm);
  if (!(l1(qm) > 0.0) || !std::isfinite(qm.real()) || !std::isfinite(qm.imag())) {
    bad = true;
    return 0.0;
  }
  return phase_change(s, rho, ta, qa, tm, qm, depth + 1, bad) + phase_change(s, rho, tm, qm, tb, qb, depth + 1, bad);
}

}  // namespace

Complex characteristic(const DelayedLoop& sys, Complex z) { return characteristic_polar(sys, std::abs(z), std::arg(z)); }

Complex frequency_response(const DelayedLoop& s, double theta) {
  Small m;
  Complex e_new, e_old;
  build(s, 1.0, theta, m, e_new, e_old);
  Complex rhs[kMaxCore];
  const int n = s.core_size();
  for (int i = 0; i < n; ++i) rhs[i] = s.b0(i) + (s.gamma_new(i) * e_new + s.gamma_old(i) * e_old) * s.cmd_w;
  eliminate(m, rhs);
  Complex h = s.d;
  for (int i = 0; i < n; ++i) h += s.c(i) * rhs[i];
  return h;
}

int zeros_inside(const DelayedLoop& s, double radius) {
  const int base = std::max(64, 4 * s.degree());
  bool bad = false;
  double total = 0.0;
  double ta = 0.0;
  Complex qa = characteristic_polar(s, radius, 0.0);
  if (!(l1(qa) > 0.0) || !std::isfinite(l1(qa))) return -1;
  for (int i = 1; i <= base && !bad; ++i) {
    const double tb = kPi * i / base;
    const Complex qb = characteristic_polar(s, radius, tb);
    if (!(l1(qb) > 0.0) || !std::isfinite(l1(qb))) return -1;
    total += phase_change(s, radius, ta, qa, tb, qb, 0, bad);
    ta = tb;
    qa = qb;
  }
  if (bad) return -1;
  // Real coefficients: the winding over the whole circle is twice the one over [0, π].
  const double wind = total / kPi;
  const double rounded = std::round(wind);
  if (std::abs(wind - rounded) > 0.25) return -1;
  return s.delay_states() + static_cast<int>(rounded);
}

namespace {

// det M(z) = a(z)·(1 − g(z)),  a = det(zI − A0),  g = z^−d·h,  h = cmd·(zI − A0)⁻¹·(Γ_new + Γ_old/z)
// (matrix determinant lemma). a and h do not depend on d; only z^−d turns fast.
struct Factors {
  Complex a;
  Complex one_minus_g;
  double h_abs;  // |h|·ρ^−d = |g|
};

Factors factors(const DelayedLoop& s, double rho, double theta) {
  const int n = s.core_size();
  Small m;
  m.n = n;
  const Complex z = std::polar(rho, theta);
  const Complex zinv = reciprocal(z);
  Complex rhs[kMaxCore];
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) m.a[i][j] = Complex(-s.a0(i, j), 0.0);
    m.a[i][i] += z;
    rhs[i] = s.gamma_new(i) + s.gamma_old(i) * zinv;
  }
  Factors f;
  f.a = eliminate(m, rhs);
  Complex h = 0.0;
  for (int i = 0; i < n; ++i) h += s.cmd(i) * rhs[i];
  const double d = s.whole;
  const Complex g = mul(h, std::polar(rho == 1.0 ? 1.0 : std::pow(rho, -d), -d * theta));
  f.one_minus_g = 1.0 - g;
  f.h_abs = std::abs(g);
  return f;
}

bool usable(const Factors& f) {
  return l1(f.a) > 0.0 && l1(f.one_minus_g) > 0.0 && std::isfinite(l1(f.a)) && std::isfinite(l1(f.one_minus_g));
}

// Phase changes of a and of 1 − g along [ta, tb], each step bisected while it turns by > π/3.
void factor_phase(const DelayedLoop& s, double rho, double ta, const Factors& fa, double tb, const Factors& fb,
                  int depth, double& total, bool& bad) {
  const Complex wa = mul(fb.a, std::conj(fa.a));
  const Complex wg = mul(fb.one_minus_g, std::conj(fa.one_minus_g));
  // |arg w| ≤ π/3 ⇔ Re w ≥ |w|/2 (no atan2 for the test).
  auto small_turn = [](const Complex& w) { return w.real() > 0.0 && 4.0 * w.real() * w.real() >= std::norm(w); };
  if ((small_turn(wa) && small_turn(wg)) || depth >= 64) {
    if (depth >= 64 && (std::abs(std::arg(wa)) > kPi / 2.0 || std::abs(std::arg(wg)) > kPi / 2.0)) bad = true;
    total += std::arg(mul(wa, wg));  // both turns ≤ π/3: their sum is the principal value
    return;
  }
  const double tm = 0.5 * (ta + tb);
  const Factors fm = factors(s, rho, tm);
  if (!usable(fm)) {
    bad = true;
    return;
  }
  factor_phase(s, rho, ta, fa, tm, fm, depth + 1, total, bad);
  factor_phase(s, rho, tm, fm, tb, fb, depth + 1, total, bad);
}

}  // namespace

int zeros_inside_factored(const DelayedLoop& s, double radius) {
  // Coarse steps where |g| < 0.9 at both ends (1 − g stays in the right half-plane, so its
  // phase cannot wind between them); steps of π/(4(d+1)) where |g| may exceed 1 (there z^−d
  // turns 1 − g around 0). a is smooth: 256 base steps plus bisection.
  constexpr int kBase = 256;
  const double fine = kPi / (4.0 * (s.whole + 2.0));
  bool bad = false;
  double total = 0.0;
  double ta = 0.0;
  Factors fa = factors(s, radius, 0.0);
  if (!usable(fa)) return -1;
  for (int i = 1; i <= kBase && !bad; ++i) {
    const double tb = kPi * i / kBase;
    Factors fb = factors(s, radius, tb);
    if (!usable(fb)) return -1;
    int parts = 1;
    if (fa.h_abs >= 0.9 || fb.h_abs >= 0.9) parts = static_cast<int>(std::ceil((tb - ta) / fine));
    double t0 = ta;
    Factors f0 = fa;
    for (int k = 1; k <= parts && !bad; ++k) {
      const double t1 = k == parts ? tb : ta + (tb - ta) * k / parts;
      const Factors f1 = k == parts ? fb : factors(s, radius, t1);
      if (!usable(f1)) return -1;
      factor_phase(s, radius, t0, f0, t1, f1, 0, total, bad);
      t0 = t1;
      f0 = f1;
    }
    ta = tb;
    fa = fb;
  }
  if (bad) return -1;
  const double wind = total / kPi;
  const double rounded = std::round(wind);
  if (std::abs(wind - rounded) > 0.25) return -1;
  return s.delay_states() + static_cast<int>(rounded);
}

bool is_stable(const DelayedLoop& s) {
  // The plain count costs 4·deg P determinants, the factored one ≥ 256: take the cheaper.
  const double r = 1.0 - kStabilityTolerance;
  return (4 * s.degree() < 512 ? zeros_inside(s, r) : zeros_inside_factored(s, r)) == s.degree();
}

std::vector<double> characteristic_polynomial(const DelayedLoop& s) {
  // P(ω^k) = ω^{k·(d+⌈f⌉)}·det M(ω^k) at K = N + 1 roots of unity, inverse DFT.
  const int n = s.degree();
  const int k_count = n + 1;
  const int nd = s.delay_states();
  std::vector<Complex> w(static_cast<std::size_t>(k_count));
  std::vector<Complex> values(static_cast<std::size_t>(k_count));
  for (int k = 0; k < k_count; ++k) {
    const double theta = 2.0 * kPi * k / k_count;
    w[static_cast<std::size_t>(k)] = std::polar(1.0, theta);
    const double turn = 2.0 * kPi * static_cast<double>((static_cast<long long>(k) * nd) % k_count) / k_count;
    values[static_cast<std::size_t>(k)] = std::polar(1.0, turn) * characteristic_polar(s, 1.0, theta);
  }
  std::vector<double> c(static_cast<std::size_t>(k_count));
  for (int j = 0; j < k_count; ++j) {
    Complex sum = 0.0;
    for (int k = 0; k < k_count; ++k) {
      const auto idx = static_cast<std::size_t>((static_cast<long long>(j) * k) % k_count);
      sum += values[static_cast<std::size_t>(k)] * std::conj(w[idx]);
    }
    c[static_cast<std::size_t>(j)] = sum.real() / k_count;
  }
  return c;
}

std::vector<Pole> polynomial_roots(std::vector<double> c) {
  // Structural zeros at z = 0 (dead-beat memory states) come out as coefficients at rounding
  // level: strip them, they are dropped like |p| ≤ 1e-9 eigenvalues.
  double scale = 0.0;
  for (double v : c) scale = std::max(scale, std::abs(v));
  std::size_t low = 0;
  while (low + 1 < c.size() && std::abs(c[low]) <= 1e-13 * scale) ++low;
  c.erase(c.begin(), c.begin() + static_cast<long>(low));
  while (c.size() > 1 && c.back() == 0.0) c.pop_back();
  const int n = static_cast<int>(c.size()) - 1;
  std::vector<Pole> z;
  if (n < 1) return z;
  // Aberth–Ehrlich: z_i ← z_i − N_i/(1 − N_i·Σ_{j≠i} 1/(z_i − z_j)), N_i = P(z_i)/P'(z_i).
  const double radius = std::clamp(std::pow(std::abs(c[0] / c[static_cast<std::size_t>(n)]), 1.0 / n), 0.1, 10.0);
  z.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) z[static_cast<std::size_t>(i)] = std::polar(radius, 2.0 * kPi * (i + 0.25) / n + 0.4);
  auto newton = [&](Complex x) {
    if (std::abs(x) <= 1.0) {
      Complex p = c[static_cast<std::size_t>(n)];
      Complex dp = 0.0;
      for (int j = n - 1; j >= 0; --j) {
        dp = dp * x + p;
        p = p * x + c[static_cast<std::size_t>(j)];
      }
      return p / dp;
    }
    // |z| > 1: the reversed polynomial R(w) = w^N·P(1/w), P/P' = 1/(w·(N − w·R'/R)).
    const Complex y = 1.0 / x;
    Complex r = c[0];
    Complex dr = 0.0;
    for (int j = 1; j <= n; ++j) {
      dr = dr * y + r;
      r = r * y + c[static_cast<std::size_t>(j)];
    }
    return 1.0 / (y * (static_cast<double>(n) - y * dr / r));
  };
  std::vector<bool> done(static_cast<std::size_t>(n), false);
  for (int iter = 0; iter < 200; ++iter) {
    bool all = true;
    for (int i = 0; i < n; ++i) {
      if (done[static_cast<std::size_t>(i)]) continue;
      const Complex zi = z[static_cast<std::size_t>(i)];
      const Complex ratio = newton(zi);
      Complex sum = 0.0;
      for (int j = 0; j < n; ++j) {
        if (j != i) sum += 1.0 / (zi - z[static_cast<std::size_t>(j)]);
      }
      const Complex step = ratio / (1.0 - ratio * sum);
      if (!std::isfinite(step.real()) || !std::isfinite(step.imag())) continue;
      z[static_cast<std::size_t>(i)] = zi - step;
      if (std::abs(step) <= 2e-14 * std::max(std::abs(zi), 1e-300)) {
        done[static_cast<std::size_t>(i)] = true;
      } else {
        all = false;
      }
    }
    if (all) break;
  }
  return z;
}

std::vector<Pole> delayed_poles(const DelayedLoop& s) {
  std::vector<Pole> poles;
  for (Pole z : polynomial_roots(characteristic_polynomial(s))) {
    if (std::abs(z) <= 1e-9) continue;
    if (std::abs(z.imag()) < 1e-12 * std::max(1.0, std::abs(z))) z = Pole(z.real(), 0.0);
    poles.push_back(z);
  }
  std::sort(poles.begin(), poles.end(), [](const Pole& l, const Pole& r) {
    if (std::abs(l) != std::abs(r)) return std::abs(l) > std::abs(r);
    if (l.real() != r.real()) return l.real() > r.real();
    return l.imag() > r.imag();
  });
  return poles;
}

}  // namespace doblab::analysis
