// doblab analyze CONFIG [--json] [--export DIR] [--gamma-s G] [--gamma-t G] [--set key=value]...
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "cli/python_script.hpp"
#include "core/analysis/analyzer.hpp"
#include "core/analysis/export_data.hpp"
#include "core/config.hpp"
#include "core/install_layout.hpp"

namespace doblab::cli {

static const char* kAnalyzeHelp =
    "usage: doblab analyze CONFIG [--json] [--export DIR] [--gamma-s G] [--gamma-t G]\n"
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
}  // namespace

int cmd_analyze(const Args& args) {
  const ScenarioArgs a = parse_scenario_args(args, {"--export", "--gamma-s", "--gamma-t"}, {"--json"});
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
  const Scenario s = load_scenario(a.config, a.overrides);
  analysis::AnalysisResult r;
  try {
    r = analysis::analyze(s, options);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(s.source_file + ": " + e.what());  // exit 2: a range the analysis cannot handle
  }
  if (has_flag(a.rest, "--json")) {
    std::cout << analysis::to_json(r).dump(2) << "\n";
  } else {
    std::cout << analysis::human_report(r);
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
        std::cerr << "doblab analyze: warning: plotting failed ("
                  << (!plot.started ? plot.error : plot.timed_out ? "timed out" : "exit " + std::to_string(plot.exit_code))
                  << "; is python3-matplotlib installed?); CSV data written\n";
      }
    }
  }
  return 0;
}

}  // namespace doblab::cli
