// The realtime cases of `doblab bench`: `doblab run` with mode=realtime at 1, 2, 5, 10 kHz
// (sample_time = 1/rate) for the plan's duration, with the monitor; from its summary.json's
// timing: state->command latency percentiles (the state's deadline stamp to the command's arrival
// at the plant), deadline-miss %, the plant's wake-up latency after each deadline and the
// controller's period jitter. Compared, rate by rate, with the periodic ping-pong of
// bench_baseline at the same period: latency vs RTT from the deadline, misses vs overruns.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "cli/bench/bench_context.hpp"

namespace doblab::bench {

// One realtime run at `hz`: doblab_run's result plus "figures" (latency_us, deadline_miss_pct,
// deadline_misses, wake_latency_us, controller_period_error_us, controller_jitter_rms_us, overruns).
nlohmann::json doblab_realtime(Context& ctx, int hz);

// The rate's entry of the result: {rate_hz, period_s, duration_s, doblab (medians and totals over
// `rt`), baseline (over `per`, the periodic ping-pong), ratios {p50, p99, miss_vs_overrun},
// repetitions}.
nlohmann::json realtime_json(const Context& ctx, int hz, const std::vector<nlohmann::json>& rt,
                             const std::vector<nlohmann::json>& per);

}  // namespace doblab::bench
