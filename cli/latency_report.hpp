// The measured loop latency of a run in the prediction (core/study/measured_latency.hpp), as
// text: `doblab analyze --latency-from RUN_DIR` and the report of a realtime `doblab run`.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "core/scenario/scenario.hpp"

namespace doblab::cli {

// What was taken from the run and the verdicts at its mean and p99 delay
// (analysis::latency_prediction_json).
std::string latency_report(const nlohmann::json& latency);

// After a realtime run: the prediction with the run's measured latency next to the observation
// (growth rate, class, overshoot), printed and added to DIR/summary.json as
// `prediction_measured_latency`. A run without a latency record prints why and changes nothing.
void report_measured_latency_prediction(const Scenario& s, const std::string& dir, std::ostream& out);

}  // namespace doblab::cli
