// The loop latency of a recorded run, for `doblab analyze CONFIG --latency-from RUN_DIR` and the
// report of a realtime `doblab run`. Per sample k, in samples of T_s:
//   realtime  timing.csv command_latency_us: state stamp (the plant's deadline t_k) → command
//             effective at the plant, injected delay included; L[k] = latency_us·1e−6 / T_s;
//             rows with −0.001 (no command for that state) are left out;
//   lockstep  (a `run` or a `simulate` directory) the loop runs in simulated time: the latency
//             each state had is the delay the run's seeded link model gave it (state path +
//             command path, docs/design.md §3), replayed from scenario.resolved.yaml — the same
//             decisions PlantLoop::fate() drew, lost states and commands left out. The wall-clock
//             round trip in a lockstep timing.csv is the middleware's; it does not enter the loop.
// The prediction takes the mean as the loop delay (the LTI model of a time-varying delay, as a
// configured jitter enters with its mean); p50/p99 are reported and the p99 verdict too.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "core/scenario/scenario.hpp"

namespace doblab::analysis {

struct MeasuredLatency {
  std::string run_dir;
  std::string mode;    // lockstep | realtime (of the run)
  std::string source;  // what the numbers were taken from, in words
  double run_sample_time = 0.0;
  std::int64_t count = 0;  // samples with a latency
  // In samples of the run's T_s.
  double mean = 0.0, p50 = 0.0, p90 = 0.0, p99 = 0.0, min = 0.0, max = 0.0;
  // In µs (wall time in realtime, simulated time in lockstep).
  double mean_us() const { return mean * run_sample_time * 1e6; }
};

// Throws std::invalid_argument naming the file and what is wrong (not a run directory, no
// summary.json, a malformed timing.csv, no latency at all).
MeasuredLatency measured_latency(const std::string& run_dir);

// The latency in samples of `sample_time` (the analysed config's T_s): mean·T_run/T_s.
double in_samples_of(const MeasuredLatency& m, double latency_samples, double sample_time);

// `s` with its loop delay replaced by `delay_samples` (state path 0, command path ⌊δ⌋ + fraction,
// no jitter): the loop analyze() predicts with the measured latency.
Scenario with_loop_delay(Scenario s, double delay_samples);

// The closed outer loop of `s` with that loop delay: {loop_delay_samples, max_pole_modulus,
// growth_rate_per_sample, zeta, omega_n, stable, classification} or {loop_delay_samples, error}.
nlohmann::json predict_with_delay(const Scenario& s, double delay_samples);

// What was taken from the run (mean, p50, p90, p99, min, max in the run's samples, the source),
// the loop delay used (the mean in samples of s's T_s), the delay it replaced, and
// predict_with_delay at the mean and at the p99.
nlohmann::json latency_prediction_json(const MeasuredLatency& m, const Scenario& s);

}  // namespace doblab::analysis
