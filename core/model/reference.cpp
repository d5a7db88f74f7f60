#include "core/model/reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace doblab {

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
  }
  return 0.0;
}

}  // namespace doblab
