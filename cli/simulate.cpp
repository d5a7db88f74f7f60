#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/base/atomic_file.hpp"
#include "core/scenario/config.hpp"
#include "core/base/run_dir_lock.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/event_log.hpp"
#include "core/scenario/session.hpp"
#include "core/runtime/simulator.hpp"

namespace doblab::cli {

static const char* kSimulateHelp =
    "usage: doblab simulate CONFIG [--out DIR] [--set key.path=value]...\n"
    "\n"
    "Runs the scenario in one process (plant, sensor, controller and the delay/loss model in\n"
    "simulated time) with the same engines as the nodes, and writes DIR/trajectory.csv,\n"
    "DIR/summary.json, DIR/events.jsonl (faults, watchdog), DIR/scenario.resolved.yaml and\n"
    "DIR/run.json.\n"
    "DIR defaults to <output.dir>/<name>-simulate.\n";

namespace {
// events.jsonl lines (runtime/event_log.hpp's format) straight into the checked temporary file.
class FileEventLog : public runtime::EventSink {
 public:
  FileEventLog(AtomicFile& out, std::string source) : out_(out), source_(std::move(source)) {}
  void event(const std::string& kind, std::int64_t k, const std::string& detail) override {
    out_.write(runtime::event_line(k, 0, source_, kind, detail).dump());
    out_.write("\n");
  }

 private:
  AtomicFile& out_;
  std::string source_;
};
}  // namespace

int cmd_simulate(const Args& args) {
  const ScenarioArgs a = parse_scenario_args(args);
  if (a.help) {
    std::cout << kSimulateHelp;
    return 0;
  }
  const Scenario s = load_scenario(a.config, a.overrides);
  const std::string dir = a.out.value_or(s.output_dir + "/" + s.name + "-simulate");
  std::filesystem::create_directories(dir);
  if (const auto busy = lock_run_dir(dir)) throw UsageError(*busy);
  // Rows are written and measured as the run makes them (O(1) memory per sample); every file
  // goes to a temporary name and appears only when the whole run has been written (all or
  // nothing: a failure leaves no partial output).
  TrajectoryCsvWriter csv(dir + "/trajectory.csv", s.output_precision);
  AtomicFile events(dir + "/events.jsonl");
  FileEventLog plant_events(events, "plant"), controller_events(events, "controller");
  RunMetrics metrics(s);
  const SimulationResult r = simulate_streaming(
      s,
      [&](const SampleRecord& rec) {
        const TrajectoryRow row = trajectory_row(rec);
        csv.append(row);
        metrics.add(row);
      },
      &plant_events, &controller_events);
  const Summary sum = metrics.summary(r.diverged, r.t_diverge);
  csv.commit();
  write_json(dir + "/trajectory.columns.json", trajectory_columns_json(s.output_precision));
  events.commit();
  nlohmann::json j = summary_json(sum);
  j["command"] = "simulate";
  j["scenario"] = scenario_json(s);
  j["states_lost"] = r.states_lost;
  j["commands_lost"] = r.commands_lost;
  j["deterministic"] = true;
  j["nondeterministic_reason"] = nullptr;
  j["complete"] = true;
  write_json(dir + "/summary.json", j);
  write_run_identity(dir, s, "", runtime::digest_of(runtime::canonical_text(s)), "simulate");
  std::cout << human_summary(s, sum) << "  wrote " << dir << "/{trajectory.csv,summary.json,events.jsonl,scenario.resolved.yaml,run.json}\n";
  return 0;
}

}  // namespace doblab::cli
