#include "core/envelope_growth.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace doblab {

std::int64_t envelope_window(double pole_angle, std::size_t n) {
  const double period = std::abs(pole_angle) > 1e-9 ? 2.0 * std::numbers::pi / std::abs(pole_angle) : 0.0;
  double w = std::max(8.0, std::ceil(2.0 * period));
  w = std::min(w, std::max(2.0, std::floor(static_cast<double>(n) / 12.0)));
  if (period == 0.0) w = std::max(2.0, std::min(64.0, std::floor(static_cast<double>(n) / 40.0)));
  return static_cast<std::int64_t>(w);
}

EnvelopeGrowth envelope_growth(const std::vector<double>& e, std::int64_t window, std::size_t usable) {
  EnvelopeGrowth g;
  g.window = window;
  usable = std::min(usable, e.size());
  if (window < 1) return g;
  const std::size_t w = static_cast<std::size_t>(window);
  const std::size_t count = usable / w;
  if (count < 3) return g;
  std::vector<double> env(count);
  double top = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    double m = 0.0;
    for (std::size_t k = i * w; k < (i + 1) * w; ++k) m = std::max(m, std::abs(e[k]));
    env[i] = m;
    top = std::max(top, m);
  }
  if (!(top > 0.0)) {
    g.rate = -std::numeric_limits<double>::infinity();
    g.classification = "decaying";
    return g;
  }
  // Usable windows: up to the first one below the rounding floor (a decayed error), taken
  // relative to the initial error (the first three windows), not to a grown one.
  const double floor = 1e-11 * std::max({env[0], env[1], env[2]});
  std::size_t end = count;
  bool hit_floor = false;
  for (std::size_t i = 0; i < count; ++i) {
    if (!(env[i] > floor)) {
      end = i;
      hit_floor = true;
      break;
    }
  }
  const std::size_t begin = end / 2;
  if (end - begin < 3) {
    if (hit_floor) g.classification = "decaying";
    return g;
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(end - begin);
  for (std::size_t i = begin; i < end; ++i) {
    const double x = (static_cast<double>(i) + 0.5) * static_cast<double>(w);
    const double y = std::log(env[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double rate = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  g.rate = rate;
  g.windows_fitted = static_cast<int>(end - begin);
  g.fit_first = static_cast<std::int64_t>(begin * w);
  g.fit_last = static_cast<std::int64_t>(end * w) - 1;
  const double change = rate * static_cast<double>(g.fit_last - g.fit_first);
  g.classification = hit_floor || change < -0.05 ? "decaying" : change > 0.05 ? "growing" : "sustained";
  return g;
}

}  // namespace doblab
