// Zero-order hold of the commanded current with commands taking effect inside a sample
// interval (docs/design.md §2, §3). A command answering state k with a loop delay of δ = (d + f)·T_s
// (d whole samples, 0 ≤ f < 1) takes effect at t_{k+d} + f·T_s; on [t_j, t_{j+1}) the plant then
// applies the held current until the first due offset, and so on: the exact ZoH with input delay.
// A command older (lower k) than the last one applied is stale and is dropped.
#pragma once

#include <cstdint>
#include <vector>

namespace doblab {

struct ZohPiece {
  double offset = 0.0;  // fraction of T_s where the piece starts
  double current = 0.0;
};

class CommandTimeline {
 public:
  explicit CommandTimeline(double initial_current = 0.0) : held_(initial_current) {}

  // The command answering state k takes effect `delay_samples` after t_k.
  void add_delayed(std::int64_t k, double delay_samples, double current);
  // The command takes effect in interval j at `fraction` of T_s (realtime arrival).
  void add_at(std::int64_t k, std::int64_t interval, double fraction, double current);

  // Pieces of interval j, in order, the first at offset 0; consumes every command due in it.
  // Commands due in an earlier interval (late) take effect at offset 0.
  void pieces(std::int64_t j, std::vector<ZohPiece>& out);
  double held() const { return held_; }
  std::int64_t last_applied_k() const { return last_k_; }
  std::int64_t stale_dropped() const { return stale_; }
  std::size_t pending() const { return queue_.size(); }
  // Safe state: drop every pending command and hold zero (stale detection is kept).
  void hold_zero() {
    queue_.clear();
    held_ = 0.0;
  }

 private:
  struct Entry {
    std::int64_t interval;
    double fraction;
    std::int64_t k;
    double current;
  };
  std::vector<Entry> queue_;  // sorted by (interval, fraction, k)
  double held_;
  std::int64_t last_k_ = -1;
  std::int64_t stale_ = 0;
};

}  // namespace doblab
