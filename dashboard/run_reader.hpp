// RunDirectory: what `doblab dashboard` and `doblab plot` replay from a run directory (docs/design.md §6):
//   trajectory.csv   required; columns found by header name (k, t, q required; q_ref, current,
//                    current_applied, tau_dis, tau_dis_hat optional);
//   timing.csv       optional (runs only): command_latency_us, deadline_miss, watchdog, late per k,
//                    turned into the cumulative counters of SeriesPoint;
//   events.jsonl     optional: one JSON object per line ({k, source, kind, detail});
//   launcher.jsonl   optional: launcher records ({kind, node, t}), placed at k = round(t/T_s);
//   summary.json     optional: metrics, timing figures, the scenario block;
//   scenario.resolved.yaml  optional: the full scenario (reference and load for the prediction);
//                    one that does not load is reported in scenario_error, not fatal (the
//                    recorded data do not depend on it);
//   run.json         optional: run id, scenario digest, doblab version.
// A run of several axes (an `axis` column) is read one joint at a time.
// The files are read through core/rundir (csv_table.hpp, columns.hpp); a malformed data file is
// a RunDirError naming the file and the line.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/rundir/csv_table.hpp"
#include "core/scenario/scenario.hpp"
#include "dashboard/series.hpp"

namespace doblab::dashboard {

using doblab::RunDirError;  // core/rundir/csv_table.hpp: the file and the line

// A planar_2r run's configuration over time (docs/design.md §12): both joints' q at every sample,
// for the page's drawing of the arm in its plane.
struct ArmPoses {
  double l1 = 0.0, l2 = 0.0;  // link lengths, m
  std::vector<double> t, q1, q2;
};

struct RunDirectory {
  std::string dir;
  std::vector<SeriesPoint> points;    // every sample, in k order
  std::vector<nlohmann::json> events; // {k, t, source, kind, detail}
  nlohmann::json summary = nlohmann::json::object();
  std::optional<Scenario> scenario;   // from scenario.resolved.yaml
  std::string scenario_error;         // why scenario.resolved.yaml did not load ("" = it did or is absent)
  nlohmann::json run = nlohmann::json::object();  // run.json
  bool has_timing = false;
  bool has_controller = false;        // trajectory.csv carried q_ref/current/tau_dis_hat
  double sample_time = 0.0;           // from the scenario, the summary, or the t column
  std::optional<std::size_t> joint;   // a run of several axes: the joint shown
  std::optional<ArmPoses> arm;        // a planar_2r run: both joints, whichever is shown
};

// `axis`: the joint of a run of several axes (required for more than one; docs/design.md §12):
// its rows, its summary.json entry, and as the scenario its decoupled loop at M_ii(q0).
RunDirectory read_run_directory(const std::string& dir, std::optional<std::size_t> axis = std::nullopt);


// Latency statistics over every sample of the run.
LatencyStats latency_stats(const RunDirectory& r);

}  // namespace doblab::dashboard
