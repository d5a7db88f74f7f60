// Sensor faults of the timeline (docs/design.md §8) applied to the measurement of sample k, in order:
//   bias:   q += b_q, v += b_v
//   noise:  q += N(0, σ_q²), v += N(0, σ_v²)   (seeded stream of its own: sensor.seed, fault index)
//   freeze: q, v ← the measurement of the last sample before the window (bias/noise included)
// The sensor itself is still sampled every k (its filter state and noise stream run on).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "core/scenario/fault_timeline.hpp"
#include "core/model/sensor.hpp"

namespace doblab {

class SensorFaults {
 public:
  SensorFaults(const FaultTimeline& t, std::uint64_t seed);
  bool empty() const { return faults_.empty(); }
  // Samples must be applied in order of k.
  Measurement apply(std::int64_t k, Measurement m);

 private:
  struct Active {
    Fault fault;
    std::mt19937_64 rng;
  };
  double normal(std::mt19937_64& rng);
  std::vector<Active> faults_;
  Measurement last_;  // the output of the previous sample
  bool have_last_ = false;
};

}  // namespace doblab
