// The analyses of a fault timeline's segments (segments.hpp), bounded in time: segments that share
// a loop share one analysis, and the distinct loops may cost at most `budget` units, one unit
// being a delay-free loop. A loop with n delay states (loop delay + position delay, whole samples
// rounded up) costs (1 + n/100)³: its eigenvalue problems are cubic in the state count. A loop
// analysed densely (a position delay beyond the structural core, loop_model.hpp) of more than 24
// states costs (states/5)³ instead: a unit is about 1 ms here, and 27 dense states took 0.13 s,
// 108 took 11 s.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "core/analysis/loop_model.hpp"

namespace doblab::analysis {

inline double loop_analysis_cost(const LoopParams& p) {
  const double n = std::ceil(std::max(0.0, p.delay_samples)) + p.position_delay.whole + (p.position_delay.fraction > 0 ? 1 : 0);
  const double r = 1.0 + n / 100.0;
  if (p.position_delay.total() > 0.0) {
    if (const PlantModel plant = plant_model(p, true); !structured(plant)) {
      const double states = dense_states(plant);
      if (states > 24) return std::max(r * r * r, std::pow(states / 5.0, 3));
    }
  }
  return r * r * r;
}

template <class Result>
class LoopMemo {
 public:
  // 3000 units: 3000 delay-free loops, 375 at 100 samples of delay, 2 at 1000. `doblab analyze`
  // (the whole analyzer per loop) took ≤ 1.6 s on timelines of 100 windows at 1000 samples and
  // 1000 inertia changes at 100 samples, which took 30 s to more than 60 s without it.
  static constexpr double kDefaultBudget = 3000.0;
  explicit LoopMemo(double budget = kDefaultBudget) : left_(budget) {}

  // analyse(p) once per distinct p; nullopt once a new loop would exceed what is left (the
  // first loop is always analysed: a single analysis is bounded by check_analysis_range).
  template <class Analyse>
  std::optional<Result> get(const LoopParams& p, Analyse&& analyse) {
    for (const auto& [q, r] : done_) {
      if (q == p) return r;
    }
    const double cost = loop_analysis_cost(p);
    if (!done_.empty() && cost > left_) {
      ++refused_;
      return std::nullopt;
    }
    done_.emplace_back(p, analyse(p));  // a throw (outside the analysis range) charges nothing
    left_ -= cost;
    return done_.back().second;
  }
  std::size_t distinct() const { return done_.size(); }
  std::size_t refused() const { return refused_; }

 private:
  double left_;
  std::size_t refused_ = 0;
  std::vector<std::pair<LoopParams, Result>> done_;
};

}  // namespace doblab::analysis
