// `doblab plot RUN_DIR... --out FILE.png|pdf`: the dashboard's panels drawn by matplotlib
// (scripts/plot_run.py), several runs overlaid. The run directories are read here (the same reader
// and prediction as the dashboard) and handed to the script as JSON; python is spawned with an argv
// (cli/python_script.hpp: posix_spawn, bounded in time), never through a shell.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "cli/python_script.hpp"
#include "core/scenario/config.hpp"
#include "core/base/install_layout.hpp"
#include "core/base/utf8.hpp"
#include "dashboard/replay.hpp"
#include "dashboard/run_reader.hpp"

extern char** environ;

namespace doblab::cli {

static const char* kPlotHelp =
    "usage: doblab plot RUN_DIR [RUN_DIR...] --out FILE.png|FILE.svg|FILE.pdf [--config CONFIG]\n"
    "                   [--manifest FILE.json] [--max-points N] [--axis I]\n"
    "\n"
    "Draws the dashboard's panels for recorded runs (overlaid): q_ref, q and the linear model's\n"
    "prediction; error; current commanded and applied; tau_dis and its estimate; deadline misses,\n"
    "late commands and telemetry lost over time; watchdog state; latency histogram with p50/p99/max;\n"
    "events and faults as markers on every time axis; predicted verdict beside the observation.\n"
    "Needs /usr/bin/python3 with matplotlib (python3-matplotlib).\n"
    "\n"
    "  --out FILE        the figure; the format follows the extension (.png, .svg or .pdf)\n"
    "  --config CONFIG   scenario for the prediction of runs without scenario.resolved.yaml\n"
    "  --manifest FILE   also write what was drawn (axes, series and their point counts) as JSON\n"
    "  --axis I          a run of several axes (robot:): draw joint I (its rows, figures and its\n"
    "                    decoupled loop's prediction at the initial configuration)\n"
    "  --max-points N    samples per run drawn (M4 decimation of every series; default 20000)\n";

static std::string plot_script() { return doblab::data_file("scripts/plot_run.py"); }

int cmd_plot(const Args& args) {
  std::vector<std::string> dirs, overrides;
  std::optional<std::string> out, config, manifest;
  double max_points = 20000;
  std::optional<std::size_t> axis;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&] {
      if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kPlotHelp;
      return 0;
    } else if (a == "--out") {
      out = value();
    } else if (a == "--config") {
      config = value();
    } else if (a == "--set") {
      overrides.push_back(value());
    } else if (a == "--manifest") {
      manifest = value();
    } else if (a == "--axis") {
      axis = joint_option(a, value());
    } else if (a == "--max-points") {
      max_points = parse_double(a, value());
      if (max_points < 3 || max_points > 1e7) throw UsageError("--max-points: expected a number in [3, 1e7]");
    } else if (a.rfind("-", 0) == 0) {
      throw UsageError("unknown option '" + a + "'");
    } else {
      dirs.push_back(a);
    }
  }
  if (dirs.empty()) throw UsageError("missing RUN_DIR (a directory written by doblab simulate or run)");
  if (!out) throw UsageError("missing --out FILE.png|FILE.pdf");
  const std::string ext = std::filesystem::path(*out).extension().string();
  if (ext != ".png" && ext != ".pdf" && ext != ".svg") {
    throw UsageError("--out " + *out + ": expected a .png, .svg or .pdf file name");
  }
  const std::filesystem::path out_dir = std::filesystem::absolute(*out).parent_path();
  if (std::error_code ec; !std::filesystem::is_directory(out_dir, ec)) {
    throw UsageError("--out " + printable(*out) + ": " + out_dir.string() + " is not a directory");
  }
  std::optional<Scenario> scenario;
  if (config) scenario = load_scenario(*config, overrides);
  if (scenario) require_one_axis(*scenario, "doblab plot");

  const std::string python = "/usr/bin/python3";
  if (!std::filesystem::exists(python)) {
    std::cerr << "doblab plot: " << python << " not found (install python3 and python3-matplotlib)\n";
    return 1;
  }
  char tmpl[] = "/tmp/doblab-plot-XXXXXX";
  if (!mkdtemp(tmpl)) throw std::runtime_error("cannot create a temporary directory");
  const std::filesystem::path tmp(tmpl);
  std::vector<std::string> argv{"--out", *out};  // after python3 and the script
  if (manifest) {
    argv.push_back("--manifest");
    argv.push_back(*manifest);
  }
  try {
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const auto run = dashboard::read_run_directory(dirs[i], axis);
      if (!run.scenario_error.empty()) {
        std::cerr << "doblab plot: warning: " << run.scenario_error << " (prediction from summary.json"
                  << (scenario ? " and --config" : "") << ")\n";
      }
      std::optional<Scenario> s = run.scenario ? run.scenario : scenario;
      const std::string path = (tmp / ("run" + std::to_string(i) + ".json")).string();
      std::ofstream(path) << dashboard::replay_payload(run, static_cast<std::size_t>(max_points), s).dump();
      argv.push_back(path);
    }
  } catch (const dashboard::RunDirError& e) {
    std::cerr << "doblab plot: " << e.what() << "\n";
    std::filesystem::remove_all(tmp);
    return 2;
  }
  const ScriptResult r = run_python_script(python, plot_script(), argv);  // bounded: 300 s
  std::filesystem::remove_all(tmp);
  if (!r.ok()) {
    std::cerr << "doblab plot: " << plot_script() << " failed (" << script_failure(python, r) << ")\n";
    return 1;
  }
  std::cout << "doblab plot: wrote " << *out << (manifest ? " and " + *manifest : std::string()) << "\n";
  return 0;
}

}  // namespace doblab::cli
