#include "core/analysis/stability_intervals.hpp"

#include <cmath>
#include <stdexcept>

namespace doblab::analysis {

namespace {

// Boundary between a (stable == sa) and b (stable != sa), geometric bisection.
double bisect_boundary(const std::function<bool(double)>& stable, double a, double b, bool sa, double rel_tol) {
  for (int i = 0; i < 200 && std::abs(b - a) > rel_tol * std::min(std::abs(a), std::abs(b)); ++i) {
    const double m = std::sqrt(a * b);
    if (stable(m) == sa) {
      a = m;
    } else {
      b = m;
    }
  }
  // The stable side of the bracket, so that the reported interval is (conservatively) stable.
  return sa ? a : b;
}

}  // namespace

std::vector<StableInterval> stable_intervals(const std::function<bool(double)>& stable, const IntervalScan& scan) {
  std::vector<StableInterval> out;
  const double decades = std::log10(scan.max / scan.min);
  if (!(scan.min > 0.0) || !(decades > 0.0) || !(decades <= 100.0)) {
    throw std::invalid_argument("stable_intervals: a scan of (0, 100] decades from a positive minimum");
  }
  const int n = std::max(2, static_cast<int>(std::ceil(decades * scan.points_per_decade)) + 1);
  double prev_p = scan.min;
  bool prev_s = stable(prev_p);
  bool open = prev_s;  // inside a stable run that started at open_lo
  double open_lo = 0.0;
  for (int i = 1; i < n; ++i) {
    const double p = i + 1 == n ? scan.max : scan.min * std::pow(10.0, decades * i / (n - 1));
    const bool s = stable(p);
    if (s != prev_s) {
      const double edge = bisect_boundary(stable, prev_p, p, prev_s, scan.rel_tol);
      if (s) {
        open = true;
        open_lo = edge;
      } else {
        out.push_back(StableInterval{open_lo, edge});
        open = false;
      }
    }
    prev_p = p;
    prev_s = s;
  }
  if (open) out.push_back(StableInterval{open_lo, std::nullopt});
  return out;
}

std::optional<StableInterval> interval_containing(const std::vector<StableInterval>& intervals, double p) {
  for (const auto& i : intervals) {
    if (p >= i.lo && (!i.hi || p <= *i.hi)) return i;
  }
  return std::nullopt;
}

}  // namespace doblab::analysis
