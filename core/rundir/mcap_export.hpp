// A run directory as one MCAP file (docs/interop.md), for Foxglove, PlotJuggler and every MCAP
// reader: JSON messages (`json` encoding) with JSON Schema schemas (`jsonschema`), written by
// core/rundir/mcap_writer.hpp. Channels:
//   /doblab/plant        per sample: k, t, q, qdot, q_meas, v_meas, current_applied, tau_dis
//   /doblab/controller   per sample: k, t, q_ref, current, tau_dis_hat, qdd_des
//                        (several axes: /doblab/joint<i>/plant and /doblab/joint<i>/controller)
//   /doblab/timing       per sample of timing.csv (when the run has one): its ten columns
//   /doblab/events       each line of events.jsonl as it is, at its sample's time
//   /doblab/prediction   summary.json's prediction and verdict (per joint for several axes), at t = 0
//   /doblab/predicted    when given (McapExportOptions::predicted): the linear model's response to
//                        the same reference, per sample t, q, q_ref — the page's prediction
//                        overlay (dashboard/prediction.hpp), to plot beside /doblab/plant.q
// Metadata records: `doblab.run` (run.json's fields), `doblab.scenario` (scenario.resolved.yaml),
// `doblab.summary` (summary.json). Log time = t_k of trajectory.csv in ns: simulated time in
// lockstep, the nominal schedule k·T_s in realtime (the measured period error is a timing field).
// Numbers are the shortest text that reads back as the same double: each equals trajectory.csv's
// value bit for bit.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace doblab {

// A run directory the export cannot read (missing, torn, not doblab's): names the file.
class McapExportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct McapExportStats {
  std::int64_t samples = 0;  // trajectory rows
  std::int64_t events = 0;
  std::int64_t messages = 0;
  std::int64_t predicted = 0;  // samples on /doblab/predicted
  std::size_t axes = 1;
};

// One sample of the predicted response (a non-finite q — the prediction diverged — is written null).
struct PredictedSample {
  double t = 0.0, q = 0.0, q_ref = 0.0;
};

struct McapExportOptions {
  std::string compression;  // "" (chunks as they are) or "zstd"
  std::vector<std::vector<PredictedSample>> predicted;  // per joint; empty: no /doblab/predicted
};

McapExportStats export_mcap(const std::string& run_dir, const std::string& mcap_path, const McapExportOptions& o = {});

// The channels' vocabulary, one home for the MCAP file and the live Foxglove feed
// (dashboard/foxglove_server.hpp): each joint's topic prefix ("/doblab/", or "/doblab/joint<i>/"
// for several axes), the JSON Schemas and a sample's two messages (into `out`, reused).
struct TrajectoryRow;
std::string channel_prefix(std::size_t axis, std::size_t axes);
std::string plant_schema();
std::string controller_schema();
void plant_message(std::string& out, const TrajectoryRow& r);
void controller_message(std::string& out, const TrajectoryRow& r);

}  // namespace doblab
