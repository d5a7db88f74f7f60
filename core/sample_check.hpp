// Validation of incoming loop samples (DESIGN.md §3): an invalid sample is rejected, counted and
// reported, never applied.
//   non_finite: NaN/Inf payload; wrong_axis: not this loop's axis; stale: k older than the last
//   accepted (or a duplicate); future: k newer than any state published; absurd: |value| beyond
//   the physical bound (kAbsurdCurrent A, kAbsurdPosition rad).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace doblab {

enum class Rejection { none = 0, non_finite, wrong_axis, stale, future, absurd, count_ };

inline constexpr double kAbsurdCurrent = 1e15;
inline constexpr double kAbsurdPosition = 1e12;

inline const char* to_string(Rejection r) {
  switch (r) {
    case Rejection::none: return "none";
    case Rejection::non_finite: return "non_finite";
    case Rejection::wrong_axis: return "wrong_axis";
    case Rejection::stale: return "stale";
    case Rejection::future: return "future";
    case Rejection::absurd: return "absurd";
    case Rejection::count_: break;
  }
  return "?";
}

// Command answering state k: valid if last_accepted < k ≤ newest_state.
inline Rejection check_command(std::uint32_t axis, std::uint32_t expected_axis, std::int64_t k, double current,
                               std::int64_t last_accepted, std::int64_t newest_state) {
  if (axis != expected_axis) return Rejection::wrong_axis;
  if (!std::isfinite(current)) return Rejection::non_finite;
  if (std::abs(current) > kAbsurdCurrent) return Rejection::absurd;
  if (k > newest_state) return Rejection::future;
  if (k <= last_accepted) return Rejection::stale;
  return Rejection::none;
}

// State k: valid if k > last_accepted (the controller answers resends of recent k before this).
inline Rejection check_state(std::uint32_t axis, std::uint32_t expected_axis, std::int64_t k, double q, double v,
                             std::int64_t last_accepted) {
  if (axis != expected_axis) return Rejection::wrong_axis;
  if (!std::isfinite(q) || !std::isfinite(v)) return Rejection::non_finite;
  if (std::abs(q) > kAbsurdPosition || std::abs(v) > kAbsurdPosition) return Rejection::absurd;
  if (k < 0) return Rejection::future;
  if (k <= last_accepted) return Rejection::stale;
  return Rejection::none;
}

struct RejectionCounts {
  std::array<std::int64_t, static_cast<std::size_t>(Rejection::count_)> by_reason{};
  void add(Rejection r) { ++by_reason[static_cast<std::size_t>(r)]; }
  std::int64_t total() const {
    std::int64_t t = 0;
    for (std::size_t i = 1; i < by_reason.size(); ++i) t += by_reason[i];
    return t;
  }
};

}  // namespace doblab
