// Observed envelope growth of a signal (the loop error e = q_ref − q), per sample, to compare with
// the predicted ln max|pole| (docs/design.md §6: "did not diverge" is not "stable").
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

// The run's class from its signals' (metrics.hpp): the worst of them, in the order
//   diverged > growing > sustained > decaying   (unknown: no fit; it ranks below all others).
// A diverged run agrees with a growing prediction; sustained is neither stable nor unstable.
int class_rank(const std::string& classification);  // 0 unknown … 4 diverged
bool unstable_class(const std::string& classification);  // growing | diverged
// A definite class (decaying, or unstable as above) and whether it matches `predicted`
// (decaying | growing).
bool definite_class(const std::string& classification);
bool classes_agree(const std::string& observed, const std::string& predicted);

// `usable` = number of leading samples that belong to the linear loop (the rest is ignored).
EnvelopeGrowth envelope_growth(const std::vector<double>& error, std::int64_t window, std::size_t usable);
// The fit above from the window maxima E_i (windows of `window` samples) alone.
EnvelopeGrowth fit_envelopes(const std::vector<double>& env, std::int64_t window);

// A window of about two periods of the predicted dominant oscillation (pole angle φ, rad per
// sample), at least 8 samples, at most n/12.
std::int64_t envelope_window(double pole_angle, std::size_t n);

// The same observation fed one sample at a time in bounded memory (a run of any length):
//   the first kRawSamples |e| are kept, so while n ≤ kRawSamples the result is exactly
//   envelope_growth(e, envelope_window(φ, n), n);
//   beyond, the window is fixed at envelope_window(φ, kRawSamples) — the same as for any longer n
//   when 2 periods ≤ kRawSamples/12 (or without a period: 64) — and only the window maxima are
//   kept; at kMaxWindows of them adjacent pairs merge (max of maxes: exactly the envelope of
//   windows twice as long), so memory stays ≤ 8·(kRawSamples + kMaxWindows) bytes.
class EnvelopeTracker {
 public:
  static constexpr std::size_t kRawSamples = std::size_t{1} << 16;
  static constexpr std::size_t kMaxWindows = std::size_t{1} << 16;

  explicit EnvelopeTracker(double pole_angle) : angle_(pole_angle) {}
  void add(double error);  // the next sample of the linear loop
  std::size_t samples() const { return n_; }
  std::int64_t window() const;  // the window result() fits with
  EnvelopeGrowth result() const;

 private:
  double angle_;
  std::size_t n_ = 0;
  std::vector<double> raw_;  // |e| while n ≤ kRawSamples
  bool windowed_ = false;
  std::int64_t w_ = 0;       // window of env_ once windowed_
  std::vector<double> env_;  // complete windows' maxima
  double open_max_ = 0.0;    // the window being filled
  std::int64_t open_n_ = 0;
};

}  // namespace doblab
