// The replay payload of one run directory, as GET /api/run/I serves it and `doblab plot` reads it:
//   meta        name, run id, mode, command, T_s, α, g_DOb, x = α·g·T_s, directory, summary.json;
//   series      series_json of decimate_m4(points, max_points) (series.hpp: every extreme and the last sample kept);
//   events      every event (events.jsonl + launcher.jsonl) with k and t;
//   stats       latency histogram and p50/p99/max over every sample, counters by reason;
//   prediction  predicted_verdict (+ predicted_response when the full scenario is known), or
//               {"error": …} when the analysis cannot be made;
//   arm         a planar_2r run (docs/design.md §12): the link lengths and both joints' q at up to
//               kArmFrames instants, for the page's drawing of the arm in its plane.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>

#include "core/scenario/scenario.hpp"
#include "dashboard/run_reader.hpp"

namespace doblab::dashboard {

inline constexpr std::size_t kArmFrames = 1000;

// The arm's poses at up to `frames` instants (every n-th sample, n in "every").
nlohmann::json arm_json(const ArmPoses& a, std::size_t frames);

// `scenario` overrides the run directory's own (scenario.resolved.yaml / summary.json).
nlohmann::json replay_payload(const RunDirectory& r, std::size_t max_points,
                              const std::optional<Scenario>& scenario = std::nullopt);

// Run metadata from a scenario (live: the monitor's; replay: the run directory's).
nlohmann::json scenario_meta(const Scenario& s);

}  // namespace doblab::dashboard
