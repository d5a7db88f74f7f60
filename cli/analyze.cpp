// doblab analyze CONFIG [--json] [--export DIR] [--gamma-s G] [--gamma-t G] [--latency-from RUN_DIR]
//                [--set key=value]...
#include <algorithm>
#include <cstdio>
#include <optional>
#include <filesystem>
#include <iostream>

#include "cli/analyze_measured.hpp"
#include "cli/commands.hpp"
#include "cli/latency_report.hpp"
#include "cli/options.hpp"
#include "core/base/number_text.hpp"
#include "cli/python_script.hpp"
#include "core/analysis/analyzer.hpp"
#include "core/analysis/export_data.hpp"
#include "core/study/measured_latency.hpp"
#include "core/analysis/segments.hpp"
#include "core/analysis/workspace.hpp"
#include "core/scenario/config.hpp"
#include "core/base/install_layout.hpp"

namespace doblab::cli {

static const char* kAnalyzeHelp =
    "usage: doblab analyze CONFIG [--json] [--export DIR] [--gamma-s G] [--gamma-t G]\n"
    "                      [--measured RUN_DIR [--settle T]]\n"
    "                      [--set key.path=value]...\n"
    "\n"
    "Discrete-time stability and robustness analysis of a scenario (docs/analysis.md). The loop\n"
    "is composed as a discrete state-space model from the blocks of core/ (exact ZoH plant with\n"
    "the loop delay network.state_delay + network.command_delay, fractions exact; the DOb\n"
    "variant; the PD; the velocity filter, digital or analog). Friction, load, saturation,\n"
    "noise, the jitter's spread and loss are not part of the linear model (the jitter's mean is).\n"
    "\n"
    "  --json          print the result as JSON instead of the human report\n"
    "  --export DIR    also write CSV data and PNG plots (|S_i|, |T_i| discrete vs continuous,\n"
    "                  root loci vs alpha and g_DOb) into DIR; plots need /usr/bin/python3 with\n"
    "                  matplotlib, otherwise only the CSVs are written (with a warning)\n"
    "  --gamma-s G     Gamma_S of Eq. 13, ||S_i|| <= 1/G, 0 < G < 1 (default 0.5)\n"
    "  --gamma-t G     Gamma_T of Eq. 14, ||T_i|| <= 1/G, 0 < G < 1 (default 0.5)\n"
    "  --measured RUN_DIR  measured |S_i|, |T_i|, |S_o| and plant-input |S| of a run with a\n"
    "                  multisine load (plant.disturbance.multisine) at its tones, vs this\n"
    "                  prediction; writes measured_sensitivity.csv (into --export DIR, which\n"
    "                  also gets the plot, or RUN_DIR); --settle T overrides the settling time (s)\n"
    "  --latency-from RUN_DIR\n"
    "                  predict with a recorded run's measured state->command latency as the loop\n"
    "                  delay (its mean, replacing network.state_delay + command_delay; p50/p99\n"
    "                  printed, and the verdict at the p99 delay): realtime runs from timing.csv,\n"
    "                  lockstep runs and simulate directories from their seeded link model\n"
    "                  (simulated time; docs/analysis.md)\n"
    "\n"
    "With linear faults in `faults:` (delay windows, inertia_change, torque_constant_change) the\n"
    "analysis is also made for each segment of the timeline (docs/faults.md): from, to, alpha, x,\n"
    "the loop delay, max|p|, verdict (`segments` in --json).\n"
    "\n"
    "A scenario that fails a constraint is reported (exit 0); bad options exit 2.\n";

namespace {
double gamma_option(const std::vector<std::string>& rest, const std::string& flag) {
  const auto text = flag_value(rest, flag);
  if (!text) return 0.5;
  const double g = parse_double(flag, *text);
  if (!(g > 0.0 && g < 1.0)) throw UsageError(flag + " must be in (0, 1), got " + *text);
  return g;
}
// The analysis of each segment of the fault timeline (analysis/segments.hpp), when it has linear
// faults: the whole analyzer on the segment's loop.
std::optional<nlohmann::json> segment_analysis(const Scenario& s, const analysis::AnalysisOptions& options) {
  if (!analysis::has_linear_faults(s.faults)) return std::nullopt;
  nlohmann::json out = nlohmann::json::array();
  // The outer-loop predictions and the whole analyses, each once per distinct loop and within a
  // budget (loop_memo.hpp).
  analysis::LoopMemo<double> poles;
  analysis::LoopMemo<analysis::AnalysisResult> analyses;
  for (const auto& seg : analysis::timeline_segments(s)) {
    const analysis::SegmentPrediction prediction = analysis::predict_segment(seg, poles);
    nlohmann::json j = analysis::segments_json({prediction})[0];
    if (!prediction.note.empty()) {  // outside the range (or the budget): its own reason stays
      out.push_back(j);
      continue;
    }
    try {
      const auto whole = analyses.get(analysis::LoopParams::from(seg.scenario),
                                      [&](const analysis::LoopParams&) { return analysis::analyze(seg.scenario, options); });
      if (!whole) {
        j["verdict"] = "outside the analysis range";
        j["note"] = analysis::kBudgetSpent;
        out.push_back(j);
        continue;
      }
      const analysis::AnalysisResult& r = *whole;
      j["max_pole_modulus"] = r.outer.max_pole_modulus;
      j["verdict"] = r.outer.stable ? "stable" : "unstable";
      j["inner_stable"] = r.inner.stable;
      j["x_max"] = r.inner.x_max;
      j["delay_margin_samples"] = r.outer.input.delay_margin_samples ? nlohmann::json(*r.outer.input.delay_margin_samples)
                                                                     : nlohmann::json(nullptr);
      j["flags"] = r.flags;
    } catch (const std::invalid_argument& e) {
      j["verdict"] = "outside the analysis range";
      j["note"] = e.what();
    }
    out.push_back(j);
  }
  return out;
}

std::string segments_report(const nlohmann::json& segs) {
  std::string text = "\nfault timeline segments (linear faults applied; docs/faults.md):\n";
  char line[320];
  std::snprintf(line, sizeof line, "  %-17s %-9s %-9s %-8s %-12s %-14s %-10s %s\n", "from - to (s)", "alpha", "x",
                "x_max", "delay (smp)", "max|p|", "verdict", "faults");
  text += line;
  for (const auto& j : segs) {
    std::string faults;  // "faults[0,2]" or "-"
    for (const auto& f : j["faults"]) {
      faults += faults.empty() ? "faults[" : ",";
      faults += std::to_string(f.get<std::size_t>());
    }
    faults += faults.empty() ? "-" : "]";
    char range[40], mod[32], xmax[32];
    std::snprintf(range, sizeof range, "%.4g - %.4g", j["from"].get<double>(), j["to"].get<double>());
    if (j["max_pole_modulus"].is_number()) {
      std::snprintf(mod, sizeof mod, "%.10g", j["max_pole_modulus"].get<double>());
    } else {
      std::snprintf(mod, sizeof mod, "n/a");
    }
    if (j.contains("x_max") && j["x_max"].is_number()) {
      std::snprintf(xmax, sizeof xmax, "%.4g", j["x_max"].get<double>());
    } else {
      std::snprintf(xmax, sizeof xmax, "n/a");
    }
    std::snprintf(line, sizeof line, "  %-17s %-9.4g %-9.4g %-8s %4.3g + %-5.3g %-14s %-10s %s\n", range,
                  j["alpha"].get<double>(), j["x"].get<double>(), xmax, j["state_delay_samples"].get<double>(),
                  j["command_delay_samples"].get<double>(), mod, j["verdict"].get<std::string>().c_str(),
                  faults.c_str());
    text += line;
  }
  // Why segments are outside the analysis range, each reason once with its count.
  std::vector<std::pair<std::string, int>> notes;
  for (const auto& j : segs) {
    if (!j.contains("note")) continue;
    const std::string n = j["note"].get<std::string>();
    auto it = std::find_if(notes.begin(), notes.end(), [&](const auto& e) { return e.first == n; });
    if (it == notes.end()) notes.emplace_back(n, 1);
    else ++it->second;
  }
  for (const auto& [n, count] : notes) text += "  " + std::to_string(count) + " segment(s) outside the range: " + n + "\n";
  return text;
}

// Each joint over the workspace (core/analysis/workspace.hpp).
int analyze_robot(const Scenario& s, const ScenarioArgs& a, const analysis::AnalysisOptions& options) {
  for (const char* flag : {"--measured", "--latency-from", "--export", "--settle"}) {
    if (flag_value(a.rest, flag)) throw UsageError(std::string(flag) + " is for a single axis; this scenario has robot: (" + s.source_file + ")");
  }
  std::vector<analysis::JointAnalysis> joints;
  try {
    joints = analysis::analyze_joints(s, options);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(s.source_file + ": " + e.what());  // exit 2: a range the analysis cannot handle
  }
  if (has_flag(a.rest, "--json")) {
    std::cout << nlohmann::json{{"robot", to_string(s.robot->model)}, {"joints", analysis::joints_json(joints)}}.dump(2) << "\n";
  } else {
    std::cout << analysis::joints_report(s, joints);
  }
  return 0;
}

}  // namespace

int cmd_analyze(const Args& args) {
  const ScenarioArgs a = parse_scenario_args(
      args, {"--export", "--gamma-s", "--gamma-t", "--measured", "--settle", "--latency-from"}, {"--json"});
  if (a.help) {
    std::cout << kAnalyzeHelp;
    return 0;
  }
  if (a.out) throw UsageError("--out is not an analyze option (use --export DIR)");
  analysis::AnalysisOptions options;
  options.gamma_s = gamma_option(a.rest, "--gamma-s");
  options.gamma_t = gamma_option(a.rest, "--gamma-t");
  const auto export_dir = flag_value(a.rest, "--export");
  if (export_dir && export_dir->empty()) throw UsageError("--export needs a directory");
  const Scenario config = load_scenario(a.config, a.overrides);
  if (config.robot) return analyze_robot(config, a, options);
  if (const auto run_dir = flag_value(a.rest, "--measured")) {  // analyze_measured.hpp
    if (flag_value(a.rest, "--latency-from")) throw UsageError("--measured and --latency-from are separate analyses");
    const auto settle = flag_value(a.rest, "--settle");
    const std::optional<double> settle_s = settle ? std::optional(parse_double("--settle", *settle)) : std::nullopt;
    if (settle_s && !(*settle_s >= 0.0 && *settle_s <= config.duration)) {
      throw UsageError("--settle must be in [0, " + write_number_text(config.duration) + "] s (the run's duration), got " +
                       *settle);
    }
    return analyze_measured(config, *run_dir, has_flag(a.rest, "--json"), export_dir, settle_s);
  }
  if (flag_value(a.rest, "--settle")) throw UsageError("--settle applies to --measured RUN_DIR only");
  Scenario s = config;
  std::optional<nlohmann::json> latency;
  if (const auto dir = flag_value(a.rest, "--latency-from")) {
    if (dir->empty()) throw UsageError("--latency-from needs a run directory");
    analysis::MeasuredLatency m;
    try {
      m = analysis::measured_latency(*dir);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--latency-from: ") + e.what());  // exit 2
    }
    const double mean = analysis::in_samples_of(m, m.mean, config.sample_time);
    s = analysis::with_loop_delay(config, mean);
    latency = analysis::latency_prediction_json(m, config);
  }
  analysis::AnalysisResult r;
  try {
    r = analysis::analyze(s, options);
  } catch (const analysis::AnalysisRangeError& e) {
    throw ConfigError(key_location(a.config, a.overrides, e.key()) + ": " + e.what());  // exit 2, file:line
  } catch (const std::invalid_argument& e) {
    throw ConfigError(s.source_file + ": " + e.what());  // exit 2: a range the analysis cannot handle
  }
  const auto segments = segment_analysis(s, options);
  if (has_flag(a.rest, "--json")) {
    nlohmann::json j = analysis::to_json(r);
    if (segments) j["segments"] = *segments;
    if (latency) j["latency_from"] = *latency;
    std::cout << j.dump(2) << "\n";
  } else {
    if (latency) std::cout << latency_report(*latency);
    std::cout << analysis::human_report(r);
    if (segments) std::cout << segments_report(*segments);
  }
  if (export_dir) {
    std::error_code ec;
    std::filesystem::create_directories(*export_dir, ec);
    if (ec) throw std::runtime_error("cannot create " + *export_dir + ": " + ec.message());
    const auto files = analysis::export_analysis_data(r, *export_dir);  // throws naming path + errno
    std::cerr << "doblab analyze: wrote " << files.size() << " files to " << *export_dir << "\n";
    const std::string script = doblab::data_file("scripts/plot_analysis.py");
    const std::string python = "/usr/bin/python3";
    if (!std::filesystem::exists(python)) {
      std::cerr << "doblab analyze: warning: " << python << " not found; plots not rendered (CSV data written)\n";
    } else if (!std::filesystem::exists(script)) {
      std::cerr << "doblab analyze: warning: " << script << " not found; plots not rendered\n";
    } else {
      // An argv, never a shell line; the absolute path keeps a leading '-' from reading as an option.
      const auto plot = run_python_script(python, script, {std::filesystem::absolute(*export_dir).string()});
      if (!plot.ok()) {
        std::cerr << "doblab analyze: warning: plotting failed (" << script_failure(python, plot) << "); CSV data written\n";
      }
    }
  }
  return 0;
}

}  // namespace doblab::cli
