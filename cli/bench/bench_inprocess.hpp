// The in-process figures of `doblab bench`: no DDS, no node.
//   simulate  core/runtime/simulator.hpp on the scenario for 1 s simulated, with and without friction
//             (coulomb = viscous = 0): samples per wall second, median of the plan's repetitions;
//   arm       core/runtime/robot_simulator.hpp on config/scenarios/arm_gravity_hold.yaml for 10 s
//             simulated (the coupled two-link arm, 8 RK4 steps per sample): joint-samples per
//             wall second (samples × 2 joints), median of the plan's repetitions;
//   mcap      core/rundir/mcap_export.hpp on a 2 s simulate of the scenario: samples per second;
//   analyze   core/analysis/analyzer.hpp on the scenario (ms, median of >= 3), and the wall time
//             of `doblab analyze CONFIG --json` as a subprocess (process start, YAML, JSON; 3 runs).
#pragma once

#include <nlohmann/json.hpp>

#include "cli/bench/bench_context.hpp"

namespace doblab::bench {

// {with_friction, without_friction}: {samples, samples_per_second, seconds, repetitions}.
nlohmann::json simulate_figures(const Context& ctx);
// {samples, joints, joint_samples_per_second, seconds, repetitions}.
nlohmann::json arm_figures(const Context& ctx);
// {samples, samples_per_second, note}: `doblab export --mcap` of a 2 s simulate of the scenario.
nlohmann::json mcap_figures(Context& ctx);
// {in_process_ms, subprocess_ms, note}; a failed subprocess is an error of the result.
nlohmann::json analyze_figures(Context& ctx);

}  // namespace doblab::bench
