#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/config.hpp"
#include "core/run_identity.hpp"
#include "core/run_output.hpp"
#include "core/runtime/session.hpp"
#include "core/simulator.hpp"

namespace doblab::cli {

static const char* kSimulateHelp =
    "usage: doblab simulate CONFIG [--out DIR] [--set key.path=value]...\n"
    "\n"
    "Runs the scenario in one process (plant, sensor, controller and the delay/loss model in\n"
    "simulated time) with the same engines as the nodes, and writes DIR/trajectory.csv,\n"
    "DIR/summary.json, DIR/scenario.resolved.yaml and DIR/run.json.\n"
    "DIR defaults to <output.dir>/<name>-simulate.\n";

int cmd_simulate(const Args& args) {
  const ScenarioArgs a = parse_scenario_args(args);
  if (a.help) {
    std::cout << kSimulateHelp;
    return 0;
  }
  const Scenario s = load_scenario(a.config, a.overrides);
  const std::string dir = a.out.value_or(s.output_dir + "/" + s.name + "-simulate");
  std::filesystem::create_directories(dir);
  const SimulationResult r = simulate(s);
  const auto rows = trajectory_rows(r);
  const Summary sum = summarize(s, rows, r.diverged, r.t_diverge);
  write_trajectory_csv(dir + "/trajectory.csv", rows);
  nlohmann::json j = summary_json(sum);
  j["command"] = "simulate";
  j["scenario"] = scenario_json(s);
  j["states_lost"] = r.states_lost;
  j["commands_lost"] = r.commands_lost;
  j["deterministic"] = true;
  j["complete"] = true;
  write_json(dir + "/summary.json", j);
  write_run_identity(dir, s, "", runtime::digest_of(runtime::canonical_text(s)), "simulate");
  std::cout << human_summary(s, sum) << "  wrote " << dir << "/{trajectory.csv,summary.json,scenario.resolved.yaml,run.json}\n";
  return 0;
}

}  // namespace doblab::cli
