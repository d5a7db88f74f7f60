#include "core/scenario/record_history.hpp"

#include <algorithm>
#include <cmath>

namespace doblab {

std::int64_t longest_monitor_downtime(const Scenario& s) {
  std::int64_t longest = 0, crashed_at = -1;
  for (const auto& step : s.faults.process_steps()) {
    if (step.node != "monitor") continue;
    if (step.action == ProcessAction::kill) {
      if (crashed_at < 0) crashed_at = step.k;
    } else if (step.action == ProcessAction::restart_cold || step.action == ProcessAction::restart_warm) {
      if (crashed_at >= 0) longest = std::max(longest, step.k - crashed_at);
      crashed_at = -1;
    }
  }
  return longest;
}

std::int64_t record_history_depth(const Scenario& s) {
  const double batch = std::max(1, s.network.telemetry_batch);
  const auto margin = static_cast<std::int64_t>(std::ceil(2.0 / (s.sample_time * batch))) + 16;
  const auto down = static_cast<std::int64_t>(std::ceil(static_cast<double>(longest_monitor_downtime(s)) / batch));
  return std::min(kMaxRecordHistory, down + margin);
}

}  // namespace doblab
