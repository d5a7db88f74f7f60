// The paper's delay model z^−d·L_o: only the position the PD sees is old, the
// DOb's velocity is current. `plant.sensor.position_delay: {samples: d, fraction: f}`:
//   q_meas[k] = q(t_k − (d + f)·T_s)       (the true plant position, then the encoder quantum)
//   v_meas[k] unchanged (q̇(t_k) or v_f(t_k))
// A fraction is the position sampled f·T_s earlier, by the exact solution of the plant over the
// interval that contains t_k − f·T_s with the current pieces that were in effect there (not an
// interpolation): PlantLoop::advance integrates [t_k, t_k + (1 − f)·T_s) a second time from the
// start of that piece, without touching the trajectory. Before t = 0 the position is held at its
// initial value: q(t < 0) = q(0).
// The analysis (loop_model.hpp) carries the same as d + ⌈f⌉ shift states after the controller.
#pragma once

#include <cstddef>
#include <vector>

namespace doblab {

struct PositionDelayParams {
  int samples = 0;        // d, whole samples, [0, kMaxPositionDelaySamples]
  double fraction = 0.0;  // f, [0, 1)
  bool active() const { return samples > 0 || fraction > 0.0; }
  double total() const { return samples + fraction; }
};

// The analysis carries the position delay as dense states: a bound that keeps it fast.
constexpr int kMaxPositionDelaySamples = 100;

// Ring of the last d + 1 values of q(t_j − f·T_s), j = k−d..k: push the value of sample k, read
// the one of sample k − d (the initial position for k − d < 0).
class PositionDelayLine {
 public:
  PositionDelayLine(const PositionDelayParams& p, double initial_position)
      : p_(p), ring_(static_cast<std::size_t>(p.samples) + 1, initial_position) {}

  const PositionDelayParams& params() const { return p_; }
  bool active() const { return p_.active(); }
  // Offset into the interval [t_k, t_k+1) at which the next sample's fractional position is taken.
  double partial_offset() const { return 1.0 - p_.fraction; }

  // value = q(t_k − f·T_s); returns q(t_k − (d + f)·T_s).
  double sample(double value) {
    ring_[head_] = value;
    head_ = (head_ + 1) % ring_.size();  // now the oldest slot: sample k − d
    return ring_[head_];
  }

 private:
  PositionDelayParams p_;
  std::vector<double> ring_;
  std::size_t head_ = 0;
};

}  // namespace doblab
