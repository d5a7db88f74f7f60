// MissRateWatch: a realtime run's deadline misses watched as they happen (docs/performance.md).
// Over windows of W = max(1000, 0.1 s of samples) consecutive samples, a window with more than
// 1 % misses gives a warning line with a suggestion: a sample time S times longer (S the
// smallest of 2, 5, 10 that brings the window's rate under 1 % if misses scale with 1/T_s), with
// g_DOb rescaled so that x = α·g·T_s stays (the PD gains are continuous-time and stay). Said once,
// and again only when a later window needs a larger S; lockstep runs never miss and are not watched.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/scenario/scenario.hpp"

namespace doblab::runtime {

// "try --set sample_time=… --set controller.dob.bandwidth=… (x = alpha*g*T_s kept at …)": the
// smallest S of 2, 5, 10 that brings `miss_rate` (a fraction) under 1 % if misses scale with 1/T_s.
std::string slower_rate_suggestion(const Scenario& s, double miss_rate);

class MissRateWatch {
 public:
  static constexpr double kThreshold = 0.01;
  explicit MissRateWatch(const Scenario& s);
  void add(bool missed);
  // The warning of the window that just ended over the threshold (once), else nullopt.
  std::optional<std::string> take_warning();

 private:
  bool active_;
  double ts_, bandwidth_, x_;
  std::int64_t window_, seen_ = 0, missed_ = 0;
  double said_factor_ = 0.0;  // the largest S warned about so far
  std::optional<std::string> pending_;
};

}  // namespace doblab::runtime
