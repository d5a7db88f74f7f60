#include "core/loop/sensor_faults.hpp"

#include <cmath>
#include <numbers>

namespace doblab {

SensorFaults::SensorFaults(const FaultTimeline& t, std::uint64_t seed) {
  for (const Fault& f : t.faults) {
    if (f.kind == FaultKind::sensor_bias || f.kind == FaultKind::sensor_noise || f.kind == FaultKind::sensor_freeze) {
      faults_.push_back({f, std::mt19937_64(seed * 0x9E3779B97F4A7C15ULL + 0x5E50ULL + f.index)});
    }
  }
}

// Box–Muller on 53-bit uniforms: the same numbers on every platform (no library distribution).
double SensorFaults::normal(std::mt19937_64& rng) {
  const double u1 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log1p(-u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

Measurement SensorFaults::apply(std::int64_t k, Measurement m) {
  bool frozen = false;
  for (Active& a : faults_) {
    if (!a.fault.active_at(k)) continue;
    switch (a.fault.kind) {
      case FaultKind::sensor_bias:
        m.q += a.fault.position;
        m.v += a.fault.velocity;
        break;
      case FaultKind::sensor_noise:
        if (a.fault.position_std > 0.0) m.q += a.fault.position_std * normal(a.rng);
        if (a.fault.velocity_std > 0.0) m.v += a.fault.velocity_std * normal(a.rng);
        break;
      case FaultKind::sensor_freeze:
        frozen = have_last_;  // a freeze from k = 0 holds the first sample
        break;
      default:
        break;
    }
  }
  if (frozen) m = last_;
  last_ = m;
  have_last_ = true;
  return m;
}

}  // namespace doblab
