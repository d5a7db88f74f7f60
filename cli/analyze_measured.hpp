// `doblab analyze CONFIG --measured RUN_DIR`: measured |S_i|, |T_i|, |S_o| and the plant-input
// |S| of a run with a multisine load, next to the prediction of CONFIG
// (core/study/measured_sensitivity.hpp, docs/analysis.md).
#pragma once

#include <optional>
#include <string>

#include "core/scenario/scenario.hpp"

namespace doblab::cli {

// Prints the comparison (or JSON), writes measured_sensitivity.csv and predicted_sensitivity.csv
// into export_dir (default RUN_DIR) and, with export_dir, the plot measured_sensitivity.png.
// Returns the exit code; bad input throws ConfigError/UsageError (exit 2).
int analyze_measured(const Scenario& config, const std::string& run_dir, bool json,
                     const std::optional<std::string>& export_dir, std::optional<double> settle_seconds);

}  // namespace doblab::cli
