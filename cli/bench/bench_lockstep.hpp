// The lockstep cases of `doblab bench`: `doblab run` with mode=lockstep for the plan's simulated
// duration, as fast as the loop goes; the figure is the plant's steps_per_second (samples per
// wall second of its loop). Variants, each compared with a baseline in bench_report:
//   no monitor            the scenario's lockstep QoS (vs the reliable and best-effort ping-pong);
//   no monitor, reliable  network.lockstep_qos=reliable (like for like with the reliable one);
//   monitor               recording (the monitor's cost = 1 - with/without);
//   dashboard client      the monitor serving the live page (--dashboard 0) with one page client
//                         reading its stream throughout (bench_dashboard; cost vs monitor alone);
//   secure                DDS Security with the bench's PKI (vs the secure ping-pong, vs unsecured).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/bench/bench_context.hpp"

namespace doblab::bench {

// reliable_qos: network.lockstep_qos=reliable, else the scenario's own; pki: with DDS Security.
nlohmann::json doblab_lockstep(Context& ctx, bool monitor, bool reliable_qos = false, const std::string& pki = "");
// With the monitor serving a connected dashboard client; its connection is an error if it failed.
nlohmann::json doblab_lockstep_dashboard(Context& ctx);
// The same with `--foxglove 0` and one Foxglove WebSocket client subscribed to every channel
// (dashboard/foxglove_client.hpp), reading everything; its counts are the result's "beside".
nlohmann::json doblab_lockstep_foxglove(Context& ctx);

// Medians of lockstep repetitions: {steps_per_second, [latency_us], repetitions (without the
// controller's end record)}.
nlohmann::json lockstep_json(const std::vector<nlohmann::json>& reps);

}  // namespace doblab::bench
