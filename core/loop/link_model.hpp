// Seeded model of one network link (state or command path), docs/design.md §3:
//   delay[k] = samples + fraction + jitter[k]   (in samples; ≥ 0)
//     jitter: uniform U[0, s) | normal N(0, s²) clamped to ±3s | exponential with mean s
//   lost[k]: Bernoulli(p), or Gilbert–Elliott with a lossless good state and a lossy bad state,
//     P(bad→good) = 1/burst_length, P(good→bad) = p·P(bad→good)/(1 − p)  (stationary loss p).
// Decisions are drawn for k = 0, 1, 2, ... in order, so every process that evaluates the same
// link with the same seed sees the same fate (this is what makes lockstep runs repeat).
// Fault windows (docs/design.md §8) on this path act on the decision of sample k: a `delay` window
// replaces the delay (its own samples + fraction + jitter), a `loss` window adds a loss with
// probability `rate` (drawn from a stream of its own, so the base stream never shifts).
#pragma once

#include <cstdint>
#include <random>

#include <vector>

#include "core/scenario/fault_timeline.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab {

// The named seeded streams of the two paths: every process draws a path's fate from its stream.
inline constexpr std::uint64_t kStateStream = 1;
inline constexpr std::uint64_t kCommandStream = 2;

struct LinkDecision {
  bool lost = false;
  double delay_samples = 0.0;
};

class LinkModel {
 public:
  LinkModel(const DelayParams& delay, double loss_probability, const LossParams& loss, std::uint64_t stream,
            std::vector<Fault> windows = {});
  // The state path (kStateStream) or the command path (kCommandStream) of a scenario, with its
  // fault windows.
  static LinkModel of(const Scenario& s, FaultPath path);
  // The decision for the next sample; `k` (default: the count of decisions so far) places it on
  // the fault timeline.
  LinkDecision next();
  LinkDecision next(std::int64_t k);
  bool impaired() const;  // any jitter or loss configured

 private:
  double uniform();
  DelayParams delay_;
  std::vector<Fault> windows_;  // delay and loss windows on this path
  std::int64_t count_ = 0;
  double p_loss_;
  LossModel model_;
  double p_bad_to_good_ = 1.0;
  double p_good_to_bad_ = 0.0;
  bool bad_ = false;
  std::mt19937_64 rng_;
  std::mt19937_64 fault_rng_;
};

}  // namespace doblab
