#include "core/rundir/envelope_growth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace doblab {

std::int64_t envelope_window(double pole_angle, std::size_t n) {
  const double period = std::abs(pole_angle) > 1e-9 ? 2.0 * std::numbers::pi / std::abs(pole_angle) : 0.0;
  double w = std::max(8.0, std::ceil(2.0 * period));
  w = std::min(w, std::max(2.0, std::floor(static_cast<double>(n) / 12.0)));
  if (period == 0.0) w = std::max(2.0, std::min(64.0, std::floor(static_cast<double>(n) / 40.0)));
  return static_cast<std::int64_t>(w);
}

int class_rank(const std::string& c) {
  if (c == "diverged") return 4;
  if (c == "growing") return 3;
  if (c == "sustained") return 2;
  if (c == "decaying") return 1;
  return 0;
}

bool unstable_class(const std::string& c) { return class_rank(c) >= 3; }

bool definite_class(const std::string& c) { return c == "decaying" || unstable_class(c); }

bool classes_agree(const std::string& observed, const std::string& predicted) {
  return observed == predicted || (predicted == "growing" && observed == "diverged");
}

EnvelopeGrowth envelope_growth(const std::vector<double>& e, std::int64_t window, std::size_t usable) {
  usable = std::min(usable, e.size());
  if (window < 1) {
    EnvelopeGrowth g;
    g.window = window;
    return g;
  }
  const std::size_t w = static_cast<std::size_t>(window);
  const std::size_t count = usable / w;
  std::vector<double> env(count);
  for (std::size_t i = 0; i < count; ++i) {
    double m = 0.0;
    for (std::size_t k = i * w; k < (i + 1) * w; ++k) m = std::max(m, std::abs(e[k]));
    env[i] = m;
  }
  return fit_envelopes(env, window);
}

EnvelopeGrowth fit_envelopes(const std::vector<double>& env, std::int64_t window) {
  EnvelopeGrowth g;
  g.window = window;
  if (window < 1) return g;
  const std::size_t w = static_cast<std::size_t>(window);
  const std::size_t count = env.size();
  if (count < 3) return g;
  double top = 0.0;
  for (double m : env) top = std::max(top, m);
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

void EnvelopeTracker::add(double error) {
  const double a = std::abs(error);
  ++n_;
  if (!windowed_) {
    if (raw_.size() < kRawSamples) {
      raw_.push_back(a);
      return;
    }
    // raw buffer full: fix the window and keep only window maxima from here on
    w_ = envelope_window(angle_, raw_.size());
    for (std::size_t i = 0; i < raw_.size(); ++i) {
      open_max_ = std::max(open_max_, raw_[i]);
      if (++open_n_ == w_) {
        env_.push_back(open_max_);
        open_max_ = 0.0;
        open_n_ = 0;
      }
    }
    std::vector<double>().swap(raw_);
    windowed_ = true;
  }
  open_max_ = std::max(open_max_, a);
  if (++open_n_ < w_) return;
  env_.push_back(open_max_);
  open_max_ = 0.0;
  open_n_ = 0;
  if (env_.size() < kMaxWindows) return;
  // merge pairs: windows of 2·w_ (kMaxWindows is even, so the open window starts a pair)
  for (std::size_t i = 0; i < env_.size() / 2; ++i) env_[i] = std::max(env_[2 * i], env_[2 * i + 1]);
  env_.resize(env_.size() / 2);
  w_ *= 2;
}

std::int64_t EnvelopeTracker::window() const { return windowed_ ? w_ : envelope_window(angle_, n_); }

EnvelopeGrowth EnvelopeTracker::result() const {
  if (windowed_) return fit_envelopes(env_, w_);
  return envelope_growth(raw_, envelope_window(angle_, n_), n_);
}

}  // namespace doblab
