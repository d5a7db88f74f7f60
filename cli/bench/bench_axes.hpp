// The axes group of `doblab bench` (docs/design.md §12): N independent axes served by one
// controller process (robot.controller_processes: one), N = 1, 2, 6, 12, 24 (--tiny: 1, 2), each
// next to the bare keyed ping-pong with N instances per exchange (doblab-pingpong --instances N)
// in the same repetition:
//   lockstep  doblab's samples/s (a sample = N states out, N commands back) against the ping-pong's
//             exchanges/s, at the lockstep QoS of the scenario (best-effort);
//   realtime  at 1 kHz: the (sample, joint) pairs whose command missed its deadline, in % of all,
//             against the ping-pong's (period, instance) pairs without a pong before the next
//             deadline (a late wake-up counts all N).
// Targets: lockstep ≥ 0.8 × the keyed ping-pong at every N; 6 axes at 1 kHz with a miss rate
// ≤ 1.2 × the bare rate.
#pragma once

#include <nlohmann/json.hpp>

#include "cli/bench/bench_context.hpp"

namespace doblab::bench {

// {"table": [{axes, lockstep{doblab, baseline, ratio}, realtime_1khz{doblab_miss_pct,
// baseline_miss_pct, ratio}}], "targets": [...]} (medians over the repetitions).
nlohmann::json axes_figures(Context& ctx);

}  // namespace doblab::bench
