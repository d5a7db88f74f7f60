#include "core/loop/link_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace doblab {

LinkModel::LinkModel(const DelayParams& delay, double loss_probability, const LossParams& loss, std::uint64_t stream,
                     std::vector<Fault> windows)
    : delay_(delay),
      windows_(std::move(windows)),
      p_loss_(loss_probability),
      model_(loss.model),
      rng_(loss.seed * 0x9E3779B97F4A7C15ULL + stream),
      fault_rng_(loss.seed * 0x9E3779B97F4A7C15ULL + stream + 0x5A17ULL) {
  if (model_ == LossModel::gilbert_elliott && p_loss_ > 0.0) {
    p_bad_to_good_ = 1.0 / loss.burst_length;
    p_good_to_bad_ = std::min(1.0, p_loss_ * p_bad_to_good_ / (1.0 - p_loss_));
  }
}

double LinkModel::uniform() {
  // 53 random bits -> [0, 1); independent of the standard library's distribution code.
  return static_cast<double>(rng_() >> 11) * 0x1.0p-53;
}

bool LinkModel::impaired() const {
  if (p_loss_ > 0.0 || (delay_.jitter && delay_.jitter->scale > 0.0)) return true;
  for (const Fault& f : windows_) {
    if (f.kind == FaultKind::loss || (f.delay.jitter && f.delay.jitter->scale > 0.0)) return true;
  }
  return false;
}

LinkModel LinkModel::of(const Scenario& s, FaultPath path) {
  const bool state = path == FaultPath::state;
  std::vector<Fault> windows;
  for (const Fault& f : s.faults.faults) {
    if ((f.kind == FaultKind::delay || f.kind == FaultKind::loss) && f.on_path(path)) windows.push_back(f);
  }
  return LinkModel(state ? s.network.state_delay : s.network.command_delay,
                   state ? s.network.loss.state : s.network.loss.command, s.network.loss,
                   state ? kStateStream : kCommandStream, std::move(windows));
}

LinkDecision LinkModel::next() { return next(count_); }

LinkDecision LinkModel::next(std::int64_t k) {
  ++count_;
  LinkDecision d;
  // Always draw the same count of numbers per sample so that settings do not shift the stream.
  const double u_loss = uniform();
  const double u_state = uniform();
  const double u1 = uniform();
  const double u2 = uniform();
  if (model_ == LossModel::bernoulli) {
    d.lost = u_loss < p_loss_;
  } else if (p_loss_ > 0.0) {
    d.lost = bad_;
    bad_ = bad_ ? !(u_state < p_bad_to_good_) : (u_state < p_good_to_bad_);
  }
  const double u_fault = static_cast<double>(fault_rng_() >> 11) * 0x1.0p-53;
  const DelayParams* delay = &delay_;
  for (const Fault& f : windows_) {
    if (!f.active_at(k)) continue;
    if (f.kind == FaultKind::delay) delay = &f.delay;
    if (f.kind == FaultKind::loss && u_fault < f.rate) d.lost = true;
  }
  double jitter = 0.0;
  if (delay->jitter && delay->jitter->scale > 0.0) {
    const double s = delay->jitter->scale;
    switch (delay->jitter->distribution) {
      case JitterDistribution::uniform:
        jitter = s * u1;
        break;
      case JitterDistribution::normal: {
        const double n = std::sqrt(-2.0 * std::log1p(-u1)) * std::cos(2.0 * std::numbers::pi * u2);
        jitter = s * std::clamp(n, -3.0, 3.0);
        break;
      }
      case JitterDistribution::exponential:
        jitter = -s * std::log1p(-u1);
        break;
    }
  }
  d.delay_samples = std::max(0.0, delay->samples + delay->fraction + jitter);
  return d;
}

}  // namespace doblab
