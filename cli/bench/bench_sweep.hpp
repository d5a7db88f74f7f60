// Sweep throughput in `doblab bench` (docs/design.md §11): points/s of the point phase of
// `doblab sweep CONFIG --grid controller.alpha=LO:HI:N --observe simulate` (analysis::evaluate_point:
// the analysis plus the simulate observation of each point, which is what sweep.json's
// points_per_second times) on 1 thread and on every core, in process so that no process start-up
// or map plotting is counted. Scaling = all-core rate / one-core rate; target ≥ 0.8·cores.
// The grid spans ±20 % around the configured α.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace doblab::bench {

struct SweepThroughput {
  unsigned cores = 0;
  int points = 0;
  std::string grid;                       // the --grid argument
  std::optional<double> one_core_pps;     // points/s with --jobs 1
  std::optional<double> all_cores_pps;    // points/s with --jobs cores
  std::optional<double> scaling;          // all / one
  double target = 0.0;                    // 0.8·cores
  std::optional<bool> met;
  std::vector<std::string> errors;
  // {figure, value, target, met} rows for the bench table, and their JSON (result["sweep"]).
  std::vector<std::vector<std::string>> rows;
  nlohmann::json json;
};

// A warm-up pass, then 1 thread, then all cores; a failure is reported in errors, not thrown.
// quick: 4 points per core, else 12.
SweepThroughput measure_sweep_throughput(const std::string& config, bool quick);

}  // namespace doblab::bench
