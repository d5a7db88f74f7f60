// Feasibility up front (docs/performance.md): before a realtime run whose plant and controller
// start here, the bare Fast DDS baseline of `doblab bench` — doblab-pingpong, one State out and
// one Command back every T_s at absolute deadlines, best-effort, the loop's QoS, loopback — runs
// for max(200 periods, 0.25 s) on this host. Its overrun % (a period whose reply is not back
// before the next deadline, or a wake-up more than T_s late, as the plant counts a deadline miss)
// is what the middleware alone misses here at this rate: said in one line before the run (with a
// slower rate that keeps x over 1 %), and put next to the run's own misses in the report.
// `--no-calibration` skips it; a calibration that fails says so and the run goes on.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/scenario/scenario.hpp"

namespace doblab::cli {

// The ping's result line (period_s, periods, overrun_pct, rtt_us, wake_latency_us…), or nullopt
// with `why` set.
std::optional<nlohmann::json> calibrate_host(const Scenario& s, std::string& why);

// The line said before the run.
std::string calibration_line(const Scenario& s, const nlohmann::json& c);

// The report's line: the run's deadline misses against the calibration's overruns.
std::string calibration_comparison(const nlohmann::json& c, double run_miss_pct);

}  // namespace doblab::cli
