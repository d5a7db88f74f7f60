// How many telemetry/controller_status batches the record writers keep for a late or restarted
// reader (docs/design.md §3, §6): the record topics are reliable and transient-local with a bounded
// keep-last history, so a monitor restarted after a `monitor_crash` still gets every sample it
// missed while down:
//   depth = ⌈D / telemetry_batch⌉ + margin,   margin = ⌈2 s / (T_s · telemetry_batch)⌉ + 16
// with D the longest monitor downtime of the fault timeline in samples (monitor_crash → the
// next monitor_restart; 0 without one). The margin covers the restart itself in realtime (a new
// process, discovery, the session join: well under 2 s here) and a monitor that starts late.
// Bounded by kMaxRecordHistory (the writers' resource limit): keep-all would hold a long run's
// whole record in the writers' memory.
#pragma once

#include <cstdint>

#include "core/scenario/scenario.hpp"

namespace doblab {

inline constexpr std::int64_t kMaxRecordHistory = 100000;  // batches
inline constexpr std::int64_t kEventHistory = 1000;        // events

// Samples between a monitor_crash and the next monitor_restart, the longest such span; a crash
// without a restart does not count (nobody comes back to read the history).
std::int64_t longest_monitor_downtime(const Scenario& s);
std::int64_t record_history_depth(const Scenario& s);

}  // namespace doblab
