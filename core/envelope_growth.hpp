// Observed envelope growth of a signal (the loop error e = q_ref − q), per sample, to compare with
// the predicted ln max|pole| (DESIGN.md §6: "did not diverge" is not "stable").
//   windows     W samples each; the envelope of window i is E_i = max |e| over it;
//   fit         least squares of ln E_i against the window centre, over the usable windows:
//               before the first sample that is not linear (current limit reached, divergence
//               bound, |q|, |v| or |I| beyond the bounds at which the engines reject samples)
//               and above the rounding floor (E_i > 1e-11·max(E_0, E_1, E_2), where a decayed
//               error is only noise), skipping the first half of them (the transient of the
//               faster modes); at least 3 windows;
//   class       growing if rate·L > +0.05, decaying if < −0.05 (the fitted envelope changed by
//               more than ≈5 % over the fitted span of L samples), sustained otherwise.
//               An error that decayed to the floor is decaying.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace doblab {

struct EnvelopeGrowth {
  std::optional<double> rate;  // per sample; nullopt when too short to fit
  std::string classification = "unknown";  // decaying | sustained | growing | unknown
  std::int64_t window = 0;                 // samples per window
  std::int64_t fit_first = 0;              // first and last sample of the fitted span
  std::int64_t fit_last = 0;
  int windows_fitted = 0;
};

// `usable` = number of leading samples that belong to the linear loop (the rest is ignored).
EnvelopeGrowth envelope_growth(const std::vector<double>& error, std::int64_t window, std::size_t usable);

// A window of about two periods of the predicted dominant oscillation (pole angle φ, rad per
// sample), at least 8 samples, at most n/12.
std::int64_t envelope_window(double pole_angle, std::size_t n);

}  // namespace doblab
