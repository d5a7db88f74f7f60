// The bare Fast DDS baseline of `doblab bench`: doblab-pingpong (bench/pingpong: the same
// generated types, loopback profile and loop QoS as doblab, nothing else) started as a pong and
// a ping on the baseline domain; the ping's last JSON line on stdout is the measurement.
//   lockstep  as fast as possible for the lockstep measurement's sample count, reliable or
//             best-effort, optionally with DDS Security (--pki): exchanges/s, RTT percentiles;
//   periodic  one exchange per period at a realtime rate, best-effort: overrun %, RTT from the
//             deadline and from the send, wake-up latency (compared in bench_realtime).
// Both children are bounded in time; a failure is an error of the result, not an exception.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/bench/bench_context.hpp"

namespace doblab::bench {

// One lockstep ping-pong; pki: with DDS Security, that PKI ("" = without); session: with
// doblab's session machinery (doblab-pingpong --session: peer tags, partition, announcement and
// progress, trust checks per sample); warmup: unmeasured exchanges first.
nlohmann::json baseline_lockstep(Context& ctx, bool reliable, const std::string& pki = "", bool session = false,
                                 std::int64_t warmup = 0);
// One periodic ping-pong at `hz` for the realtime duration of that rate (session: as above).
nlohmann::json baseline_periodic(Context& ctx, int hz, bool session = false);
// The keyed ping-pong of the axes group (doblab-pingpong --instances N: N states and N replies
// per exchange): `count` lockstep exchanges, or `duration` s periodic at `hz`.
nlohmann::json baseline_keyed_lockstep(Context& ctx, bool reliable, int instances, std::int64_t count);
nlohmann::json baseline_keyed_periodic(Context& ctx, int hz, int instances, double duration);
// The secure baseline uses the loop QoS of the secure doblab run it is compared with.
bool secure_baseline_reliable(const Scenario& s);

// Medians of lockstep repetitions: {exchanges_per_second, rtt_us, resends (sum), repetitions}.
nlohmann::json lockstep_baseline_json(const std::vector<nlohmann::json>& reps);

}  // namespace doblab::bench
