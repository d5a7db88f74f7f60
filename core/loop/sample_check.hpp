// Validation of incoming loop samples (docs/design.md §3): an invalid sample is rejected, counted and
// reported, never applied. Validation comes before any resend/duplicate shortcut.
//   foreign:     from a writer outside the session (decided by the transport, counted here)
//   non_finite:  NaN/Inf payload;  wrong_axis: not this loop's axis
//   horizon:     k outside [0, horizon) — the run has `horizon` samples, so no genuine sample
//                can carry a negative or a later k (sentinels such as −1 or INT64_MIN land here)
//   stale:       k older than the last accepted (or a duplicate with other values)
//   future:      a command for a state not yet published
//   absurd:      |value| beyond the physical bound (kAbsurdCurrent A, kAbsurdPosition rad)
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace doblab {

enum class Rejection { none = 0, foreign, non_finite, wrong_axis, horizon, stale, future, absurd, count_ };

inline constexpr double kAbsurdCurrent = 1e15;
inline constexpr double kAbsurdPosition = 1e12;
inline constexpr std::int64_t kNoHorizon = std::numeric_limits<std::int64_t>::max();

inline const char* to_string(Rejection r) {
  switch (r) {
    case Rejection::none: return "none";
    case Rejection::foreign: return "foreign";
    case Rejection::non_finite: return "non_finite";
    case Rejection::wrong_axis: return "wrong_axis";
    case Rejection::horizon: return "horizon";
    case Rejection::stale: return "stale";
    case Rejection::future: return "future";
    case Rejection::absurd: return "absurd";
    case Rejection::count_: break;
  }
  return "?";
}

// Command answering state k: valid if last_accepted < k ≤ newest_state and 0 ≤ k < horizon.
inline Rejection check_command(std::uint32_t axis, std::uint32_t expected_axis, std::int64_t k, double current,
                               std::int64_t last_accepted, std::int64_t newest_state,
                               std::int64_t horizon = kNoHorizon) {
  if (axis != expected_axis) return Rejection::wrong_axis;
  if (!std::isfinite(current)) return Rejection::non_finite;
  if (std::abs(current) > kAbsurdCurrent) return Rejection::absurd;
  if (k < 0 || k >= horizon) return Rejection::horizon;
  if (k > newest_state) return Rejection::future;
  if (k <= last_accepted) return Rejection::stale;
  return Rejection::none;
}

// The content checks of a state (axis, finite, magnitude, 0 ≤ k < horizon), without ordering:
// a resend of an answered state must pass these too before it is answered again.
inline Rejection check_state_content(std::uint32_t axis, std::uint32_t expected_axis, std::int64_t k, double q,
                                     double v, std::int64_t horizon = kNoHorizon) {
  if (axis != expected_axis) return Rejection::wrong_axis;
  if (!std::isfinite(q) || !std::isfinite(v)) return Rejection::non_finite;
  if (std::abs(q) > kAbsurdPosition || std::abs(v) > kAbsurdPosition) return Rejection::absurd;
  if (k < 0 || k >= horizon) return Rejection::horizon;
  return Rejection::none;
}

// State k: content valid and k > last_accepted.
inline Rejection check_state(std::uint32_t axis, std::uint32_t expected_axis, std::int64_t k, double q, double v,
                             std::int64_t last_accepted, std::int64_t horizon = kNoHorizon) {
  const Rejection r = check_state_content(axis, expected_axis, k, q, v, horizon);
  if (r != Rejection::none) return r;
  if (k <= last_accepted) return Rejection::stale;
  return Rejection::none;
}

struct RejectionCounts {
  std::array<std::int64_t, static_cast<std::size_t>(Rejection::count_)> by_reason{};
  void add(Rejection r) { ++by_reason[static_cast<std::size_t>(r)]; }
  std::int64_t of(Rejection r) const { return by_reason[static_cast<std::size_t>(r)]; }
  std::int64_t total() const {
    std::int64_t t = 0;
    for (std::size_t i = 1; i < by_reason.size(); ++i) t += by_reason[i];
    return t;
  }
};

}  // namespace doblab
