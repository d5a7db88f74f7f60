// Sweep throughput in `doblab bench` (issue 13, DESIGN.md §11): points/s of the real
// `doblab sweep CONFIG --grid controller.alpha=LO:HI:N --observe simulate` with --jobs 1 and with
// --jobs <all cores>, each a subprocess whose sweep.json reports its own points/s (the sweep's
// work only, no process start-up). Scaling = all-core rate / one-core rate; target ≥ 0.8·cores.
// The grid spans a stable α range around the configured α, so every point is observed for the
// same predicted-rate-bound number of samples.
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

// Runs the two sweeps in `work_dir` (each bounded in time; a failure is reported in errors, not
// thrown). quick: 4 points per core, else 12.
SweepThroughput measure_sweep_throughput(const std::string& doblab, const std::string& config,
                                         const std::string& work_dir, bool quick);

}  // namespace doblab::bench
