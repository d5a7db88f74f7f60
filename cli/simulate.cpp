#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/base/atomic_file.hpp"
#include "core/base/number_text.hpp"
#include "core/scenario/config.hpp"
#include "core/base/run_dir_lock.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/event_log.hpp"
#include "core/scenario/session.hpp"
#include "core/runtime/robot_simulator.hpp"
#include "core/runtime/simulator.hpp"
#include "core/analysis/workspace.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <memory>

namespace doblab::cli {

static const char* kSimulateHelp =
    "usage: doblab simulate CONFIG [--out DIR] [--force] [--mcap FILE] [--set key.path=value]...\n"
    "\n"
    "Runs the scenario in one process (plant, sensor, controller and the delay/loss model in\n"
    "simulated time) with the same engines as the nodes, and writes DIR/trajectory.csv,\n"
    "DIR/summary.json, DIR/events.jsonl (faults, watchdog), DIR/scenario.resolved.yaml and\n"
    "DIR/run.json.\n"
    "DIR defaults to <output.dir>/<name>-simulate. A DIR that holds a finished run is refused\n"
    "(exit 2, naming it) unless --force, which first removes doblab's files in it (and only those).\n"
    "--mcap FILE also writes the run as one MCAP file (doblab export, docs/interop.md).\n"
    "Ctrl-C (SIGINT) or SIGTERM stops the run and leaves no partial or temporary file (exit 130).\n";

namespace {
// SIGINT and SIGTERM stop a simulate between two samples; the writers' temporary files go with
// the unwinding (core/base/atomic_file.hpp), so nothing partial is left. Previous handlers return.
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }
struct Interrupted {};
class StopSignals {
 public:
  StopSignals() {
    g_stop = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};
void stop_point() {
  if (g_stop) throw Interrupted{};
}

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
// The run of a scenario with robot: (core/runtime/robot_simulator.hpp) into `dir`: the
// trajectory and its sidecar; returns summary.json's figures and the report's text.
std::string simulate_axes(const Scenario& s, const std::string& dir, FileEventLog& plant_events,
                          FileEventLog& controller_events, nlohmann::json& j) {
  const bool with_axis = s.axes.size() > 1;
  TrajectoryCsvWriter csv(dir + "/trajectory.csv", s.output_precision, with_axis);
  std::vector<std::unique_ptr<RunMetrics>> metrics;
  std::vector<Scenario> models;  // each joint's decoupled loop at M_ii(q0): the prediction's
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    models.push_back(analysis::decoupled_joint(s, i, analysis::joint_range(s, i).inertia_initial));
  }
  for (const Scenario& m : models) metrics.push_back(std::make_unique<RunMetrics>(m));
  const RobotSimulation r = simulate_robot(
      s,
      [&](std::size_t axis, const SampleRecord& rec) {
        stop_point();
        const TrajectoryRow row = trajectory_row(rec);
        csv.append(row, axis);
        metrics[axis]->add(row);
      },
      &plant_events, &controller_events);
  std::vector<Summary> sums;
  std::int64_t states_lost = 0, commands_lost = 0;
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    sums.push_back(metrics[i]->summary(r.diverged, r.t_diverge));
    if (s.robot->model == RobotModel::planar_2r) {
      sums.back().predicted_outside_model.push_back("coupling, gravity and M_ii(q) away from the initial configuration");
    }
    states_lost += r.axes[i].states_lost;
    commands_lost += r.axes[i].commands_lost;
  }
  csv.commit();
  write_json(dir + "/trajectory.columns.json", trajectory_columns_json(s.output_precision, with_axis));
  j = robot_summary_json(s, sums);
  j["states_lost"] = states_lost;
  j["commands_lost"] = commands_lost;
  j["scenario"] = {{"name", s.name}, {"mode", to_string(s.mode)}, {"sample_time", s.sample_time},
                   {"duration", s.duration}, {"robot", to_string(s.robot->model)}, {"axes", s.axes.size()}};
  std::string text;
  const std::vector<analysis::JointAnalysis> joints = analysis::analyze_joints(s);
  const nlohmann::json workspace = analysis::joints_json(joints);
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    j["axes"][i]["scenario"] = scenario_json(models[i]);  // alpha, x at M_ii(q0)
    j["axes"][i]["workspace"] = workspace[i];              // the joint over the workspace (analyze)
    text += "axis " + std::to_string(i) + " (predicted at M_ii of the initial configuration):\n" + human_summary(models[i], sums[i]);
    text += std::string("  over the workspace (M_ii in [") + write_number_text(joints[i].range.inertia_min) + ", " +
            write_number_text(joints[i].range.inertia_max) + "]): " +
            (joints[i].stable_over_workspace ? "stable" : "NOT stable (doblab analyze)") + "\n";
  }
  if (s.axes.size() > 1) {
    text += "run: " + j["observed"]["classification"].get<std::string>() + " (the worst axis, " +
            std::to_string(j["observed"]["axis"].get<std::size_t>()) + ")\n";
  }
  return text;
}

}  // namespace

namespace {

// One axis into `dir`: trajectory and sidecar; summary.json's figures into `j`; the report.
std::string simulate_one_axis(const Scenario& s, const std::string& dir, FileEventLog& plant_events,
                              FileEventLog& controller_events, nlohmann::json& j) {
  TrajectoryCsvWriter csv(dir + "/trajectory.csv", s.output_precision);
  RunMetrics metrics(s);
  const SimulationResult r = simulate_streaming(
      s,
      [&](const SampleRecord& rec) {
        stop_point();
        const TrajectoryRow row = trajectory_row(rec);
        csv.append(row);
        metrics.add(row);
      },
      &plant_events, &controller_events);
  const Summary sum = metrics.summary(r.diverged, r.t_diverge);
  csv.commit();
  write_json(dir + "/trajectory.columns.json", trajectory_columns_json(s.output_precision));
  j = summary_json(sum);
  j["scenario"] = scenario_json(s);
  j["states_lost"] = r.states_lost;
  j["commands_lost"] = r.commands_lost;
  return human_summary(s, sum);
}

}  // namespace

int cmd_simulate(const Args& args) {
  const ScenarioArgs a = parse_scenario_args(args, {"--mcap"});
  if (a.help) {
    std::cout << kSimulateHelp;
    return 0;
  }
  const Scenario s = load_scenario(a.config, a.overrides);
  for (const std::string& n : plausibility_notes(s)) std::cerr << "doblab simulate: note: " << n << "\n";
  const std::string dir = a.out.value_or(s.output_dir + "/" + s.name + "-simulate");
  std::filesystem::create_directories(dir);
  if (const auto busy = lock_run_dir(dir)) throw UsageError(*busy);
  if (a.force) {
    clear_run_files(dir);
  } else if (const auto held = finished_run_in(dir)) {
    throw UsageError(*held);
  }
  const StopSignals signals;
  try {
    // Rows are written and measured as the run makes them (O(1) memory per sample); every file
    // goes to a temporary name and appears only when the whole run has been written (all or
    // nothing: a failure or a stop leaves no partial output).
    AtomicFile events(dir + "/events.jsonl");
    FileEventLog plant_events(events, "plant"), controller_events(events, "controller");
    nlohmann::json j;
    const std::string report = s.robot ? simulate_axes(s, dir, plant_events, controller_events, j)
                                       : simulate_one_axis(s, dir, plant_events, controller_events, j);
    events.commit();
    j["command"] = "simulate";
    j["deterministic"] = true;
    j["nondeterministic_reason"] = nullptr;
    j["complete"] = true;
    write_json(dir + "/summary.json", j);
    write_run_identity(dir, s, "", runtime::digest_of(runtime::canonical_text(s)), "simulate");
    std::cout << report << "  wrote " << dir << "/{trajectory.csv,summary.json,events.jsonl,scenario.resolved.yaml,run.json}\n";
  } catch (const Interrupted&) {
    std::cerr << "doblab simulate: interrupted at a signal; nothing written into " << dir << "\n";
    return 130;
  }
  if (const auto mcap = flag_value(a.rest, "--mcap")) return write_mcap(dir, *mcap, "doblab simulate");
  return 0;
}

}  // namespace doblab::cli
