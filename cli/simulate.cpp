#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/run_identity.hpp"
#include "core/run_output.hpp"
#include "core/runtime/event_log.hpp"
#include "core/runtime/session.hpp"
#include "core/simulator.hpp"

namespace doblab::cli {

static const char* kSimulateHelp =
    "usage: doblab simulate CONFIG [--out DIR] [--set key.path=value]...\n"
    "\n"
    "Runs the scenario in one process (plant, sensor, controller and the delay/loss model in\n"
    "simulated time) with the same engines as the nodes, and writes DIR/trajectory.csv,\n"
    "DIR/summary.json, DIR/events.jsonl (faults, watchdog), DIR/scenario.resolved.yaml and\n"
    "DIR/run.json.\n"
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
  std::ostringstream event_lines;  // written with the other outputs, all or nothing
  runtime::EventLog plant_events(event_lines, "plant"), controller_events(event_lines, "controller");
  const SimulationResult r = simulate(s, true, &plant_events, &controller_events);
  const auto rows = trajectory_rows(r);
  const Summary sum = summarize(s, rows, r.diverged, r.t_diverge);
  write_run_trajectory(dir, rows, s);  // trajectory.csv at output.precision + its columns sidecar
  {
    AtomicFile events(dir + "/events.jsonl");
    events.write(event_lines.str());
    events.commit();
  }
  nlohmann::json j = summary_json(sum);
  j["command"] = "simulate";
  j["scenario"] = scenario_json(s);
  j["states_lost"] = r.states_lost;
  j["commands_lost"] = r.commands_lost;
  j["deterministic"] = true;
  j["complete"] = true;
  write_json(dir + "/summary.json", j);
  write_run_identity(dir, s, "", runtime::digest_of(runtime::canonical_text(s)), "simulate");
  std::cout << human_summary(s, sum) << "  wrote " << dir << "/{trajectory.csv,summary.json,events.jsonl,scenario.resolved.yaml,run.json}\n";
  return 0;
}

}  // namespace doblab::cli
