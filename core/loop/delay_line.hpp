// One path's injected impairment (docs/design.md §7): the path's link model (core/loop/link_model.hpp,
// drawn from the path's named seeded stream, with its fault windows) decides each sample's fate
// — lost, or δ samples late — and the delay acts in one of two time bases:
//   simulated time: fate(k); the caller delays sample k by δ·T_s of simulated time (PlantLoop:
//                   δ enters the exact ZoH of command_timeline.hpp). lockstep and simulate.
//   wall time:      admit(k, sample, a) holds a sample that arrived at a (CLOCK_MONOTONIC ns)
//                   until a + round(δ·T_s); pop_due() releases in release order (ties: arrival
//                   order). The realtime nodes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <variant>
#include <vector>

#include "core/loop/link_model.hpp"

namespace doblab {

template <class T = std::monostate>
class DelayLine {
 public:
  struct Held {
    std::int64_t release_ns = 0;
    std::uint64_t seq = 0;
    T sample{};
  };

  DelayLine(const Scenario& s, FaultPath path)
      : link_(LinkModel::of(s, path)), ts_ns_(static_cast<double>(std::llround(s.sample_time * 1e9))) {
    heap_.reserve(256);  // a realtime loop's usual backlog: no allocation per sample
  }

  // Simulated time: the fate of sample k (decisions are drawn in call order).
  LinkDecision fate(std::int64_t k) { return link_.next(k); }
  bool impaired() const { return link_.impaired(); }

  // Wall time: sample k arrived at arrival_ns; false if the link model loses it.
  bool admit(std::int64_t k, const T& sample, std::int64_t arrival_ns) {
    const LinkDecision d = link_.next(k);
    if (d.lost) return false;
    heap_.push_back({arrival_ns + std::llround(d.delay_samples * ts_ns_), seq_++, sample});
    std::push_heap(heap_.begin(), heap_.end(), later);
    return true;
  }
  // The next held sample if it is released before `before_ns` (or any, with `all`).
  bool pop_due(std::int64_t before_ns, Held& out, bool all = false) {
    if (heap_.empty() || (!all && heap_.front().release_ns >= before_ns)) return false;
    std::pop_heap(heap_.begin(), heap_.end(), later);
    out = heap_.back();
    heap_.pop_back();
    return true;
  }
  std::optional<std::int64_t> next_release() const {
    if (heap_.empty()) return std::nullopt;
    return heap_.front().release_ns;
  }
  std::size_t held() const { return heap_.size(); }

 private:
  static bool later(const Held& a, const Held& b) {  // min-heap on (release, arrival order)
    return a.release_ns != b.release_ns ? a.release_ns > b.release_ns : a.seq > b.seq;
  }
  LinkModel link_;
  double ts_ns_;
  std::vector<Held> heap_;
  std::uint64_t seq_ = 0;
};

}  // namespace doblab
