#include "core/model/reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace doblab {

namespace {
double min_jerk_at(const std::vector<Waypoint>& w, double t) {
  if (w.empty()) return 0.0;
  if (t <= w.front().time) return w.front().position;
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    if (t >= w[i + 1].time) continue;
    const double s = (t - w[i].time) / (w[i + 1].time - w[i].time);
    return w[i].position + (w[i + 1].position - w[i].position) * s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
  }
  return w.back().position;
}
}  // namespace

double reference_at(const ReferenceParams& ref, double t) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  switch (ref.type) {
    case ReferenceType::step:
      return t >= ref.time ? ref.amplitude : 0.0;
    case ReferenceType::smooth_step: {
      const double s = std::clamp((t - ref.time) / ref.duration, 0.0, 1.0);
      return ref.amplitude * s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
    }
    case ReferenceType::sine:
      return ref.amplitude * std::sin(two_pi * ref.frequency * t);
    case ReferenceType::chirp: {
      if (t < ref.time) return 0.0;
      const double tau = t - ref.time;
      const double T = ref.duration;
      if (tau <= T) return ref.amplitude * std::sin(two_pi * (ref.f0 * tau + (ref.f1 - ref.f0) * tau * tau / (2.0 * T)));
      const double phase_T = ref.f0 * T + (ref.f1 - ref.f0) * T / 2.0;
      return ref.amplitude * std::sin(two_pi * (phase_T + ref.f1 * (tau - T)));
    }
    case ReferenceType::min_jerk:
      return min_jerk_at(ref.waypoints, t);
  }
  return 0.0;
}

}  // namespace doblab
