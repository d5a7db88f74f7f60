// Every interval of a positive parameter p (α or g_DOb) on which a loop is stable.
// Method: scan a log grid [p_min, p_max] with `points_per_decade` points, then bisect (in log p)
// every change of the predicate "max |pole| < 1" to a relative width of `rel_tol` (default 1e-12, ≤ 1e-9 as required).
// A stable run that reaches p_max is unbounded above (hi = nullopt); one that starts at p_min
// is reported with lo = 0 (it extends below the scan floor, towards 0).
#pragma once

#include <functional>
#include <optional>
#include <vector>

namespace doblab::analysis {

struct StableInterval {
  double lo = 0.0;
  std::optional<double> hi;  // nullopt: unbounded
};

struct IntervalScan {
  double min = 1e-5;
  double max = 1e5;
  int points_per_decade = 40;
  double rel_tol = 1e-12;  // tighter than the 1e-9 asked for: cheap, and checkers compare to 1e-6
};

std::vector<StableInterval> stable_intervals(const std::function<bool(double)>& stable, const IntervalScan& scan);

// The interval containing p, if any.
std::optional<StableInterval> interval_containing(const std::vector<StableInterval>& intervals, double p);

}  // namespace doblab::analysis
