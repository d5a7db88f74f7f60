// From the repetitions of `doblab bench` to its verdict: each case's medians (bench_baseline,
// bench_lockstep, bench_realtime) placed in the result, the ratios doblab / baseline, and the
// targets those ratios are held to (docs/performance.md), each {name, value, target, met}.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli/bench/bench_context.hpp"

namespace doblab::bench {

// Every repetition's result, per case (filled by the A B B A orchestration in bench.cpp).
struct Repetitions {
  std::vector<nlohmann::json> baseline_reliable, baseline_best_effort;  // lockstep ping-pong
  std::vector<nlohmann::json> no_monitor, no_monitor_reliable_qos, monitor, dashboard, foxglove;  // doblab lockstep
  std::vector<nlohmann::json> secure_baseline, secure_lockstep;  // DDS Security
  // Sessions cost: the same ping-pong bare and with the session machinery (--session), lockstep
  // with the scenario's lockstep QoS, and periodic at the highest rate.
  std::vector<nlohmann::json> session_bare, session_pingpong, session_periodic_bare, session_periodic;
  std::map<int, std::vector<nlohmann::json>> realtime, periodic;  // per rate: doblab, ping-pong
};

// Sets result["baseline"], ["lockstep"], ["security"], ["realtime"], ["ratios"] and ["targets"].
void summarize(const Context& ctx, const Repetitions& reps, nlohmann::json& result);

}  // namespace doblab::bench
