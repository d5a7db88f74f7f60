#include "nodes/node_options.hpp"

#include <algorithm>
#include <cstdlib>
#include <iostream>

#include "core/runtime/robot_plant.hpp"
#include "core/scenario/config.hpp"
#include "core/base/http_address.hpp"
#include "core/base/number_text.hpp"
#include "core/base/regular_file.hpp"
#include "core/scenario/session.hpp"

namespace doblab::transport {

namespace {
[[noreturn]] void usage_error(const char* program, const std::string& msg) {
  std::cerr << program << ": " << msg << " (see " << program << " --help)\n";
  std::exit(2);
}
// "0,2,5": joint indices below kMaxAxes, each once, in increasing order.
std::vector<std::uint32_t> parse_axes(const char* program, const std::string& v) {
  std::vector<std::uint32_t> axes;
  std::size_t from = 0;
  while (from <= v.size()) {
    const std::size_t comma = std::min(v.find(',', from), v.size());
    const std::string item = v.substr(from, comma - from);
    const auto n = parse_finite_number(item);
    if (!n || *n < 0 || *n >= static_cast<double>(kMaxAxes) || *n != static_cast<double>(static_cast<long>(*n)) ||
        (!axes.empty() && *n <= axes.back())) {
      usage_error(program, "--axes: expected increasing joint indices 0-" + std::to_string(kMaxAxes - 1) +
                               " separated by commas, got '" + v + "'");
    }
    axes.push_back(static_cast<std::uint32_t>(*n));
    from = comma + 1;
  }
  return axes;
}
// [ADDR:]PORT of a server flag (--http, --foxglove), or a usage error naming the flag.
std::string address(const char* program, const std::string& flag, const std::string& v) {
  try {
    parse_http_address(v);
  } catch (const std::invalid_argument& e) {
    usage_error(program, flag + ": " + e.what());
  }
  return v;
}
}  // namespace

NodeOptions parse_node_options(int argc, char** argv, const char* program, const char* description) {
  NodeOptions o;
  o.program = program;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(program, a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << "usage: " << program
                << " --config FILE [--set key.path=value]... [--out DIR] [--match-timeout S]\n"
                   "       [--run-id HEX] [--parent PID] [--no-monitor] [--http [ADDR:]PORT] [--resume]\n"
                   "       [--profile]\n\n"
                   "  --run-id HEX  the session to own (plant) or join (controller, monitor); without it\n"
                   "                the plant makes one and the others join the one live session\n"
                   "  --parent PID  (set by doblab run) stop when that process is gone\n"
                   "  --http [ADDR:]PORT  (monitor) serve the live dashboard, 127.0.0.1 unless ADDR\n"
                   "  --foxglove [ADDR:]PORT  (monitor) serve the run live over the Foxglove WebSocket\n"
                   "                      protocol (docs/interop.md), 127.0.0.1 unless ADDR\n"
                   "  --warm-start FILE   (controller) start from this checkpoint (set by doblab run)\n"
                   "  --standby           (controller) run as the hot standby (set by doblab run)\n"
                   "  --resume            (monitor) a restart: reopen --out's record (trajectory.csv,\n"
                   "                      timing.csv, events.jsonl), drop a torn last line, append after it\n"
                   "  --profile           where each thread of the node spent the loop's time (on CPU,\n"
                   "                      runnable, asleep, context switches) in its end record\n"
                   "  --axes I[,J...]     (controller of a robot) the joints it serves; without it, all\n"
                   "                      (robot.controller_processes: per_axis wants exactly one each);\n"
                   "                      (monitor of a robot, with --http) the one joint its live page shows\n\n"
                << description << "\n";
      std::exit(0);
    } else if (a == "--config") {
      o.config = value();
    } else if (a == "--set") {
      o.overrides.push_back(value());
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--match-timeout") {
      const std::string v = value();
      const auto seconds = parse_finite_number(v);
      o.match_timeout = seconds.value_or(0.0);
      if (!(o.match_timeout > 0.0 && o.match_timeout <= 3600.0)) {
        usage_error(program, "--match-timeout: expected seconds in (0, 3600], got '" + v + "'");
      }
    } else if (a == "--parent") {
      const std::string v = value();
      const auto pid = parse_finite_number(v);
      if (!pid || *pid < 2 || *pid > 4194304 || *pid != static_cast<long>(*pid)) {
        usage_error(program, "--parent: expected a process id, got '" + v + "'");
      }
      o.parent_pid = static_cast<long>(*pid);
    } else if (a == "--run-id") {
      const std::string v = value();
      o.run_id = runtime::parse_run_id(v);
      if (!o.run_id) usage_error(program, "--run-id: expected 1-16 hex digits, not all zero, got '" + v + "'");
    } else if (a == "--no-monitor") {
      o.expect_monitor = false;
    } else if (a == "--http" || a == "--foxglove") {  // checked here, before the node waits for a session
      (a == "--http" ? o.http : o.foxglove) = address(program, a, value());
    } else if (a == "--warm-start") {
      o.warm_start = value();
      if (const auto why = regular_file_problem(*o.warm_start)) usage_error(program, "--warm-start " + *o.warm_start + ": " + *why);
    } else if (a == "--standby") {
      o.standby = true;
    } else if (a == "--profile") {
      o.profile = true;
    } else if (a == "--resume") {
      o.resume = true;
    } else if (a == "--axes") {
      o.axes = parse_axes(program, value());
    } else {
      usage_error(program, "unknown argument '" + a + "'");
    }
  }
  if (o.config.empty()) usage_error(program, "missing --config FILE");
  return o;
}

namespace {
// --axes names joints of the scenario's robot; per_axis controllers serve one joint each, and a
// monitor's live page (--http) shows one.
void check_axes_option(const Scenario& s, const NodeOptions& o) {
  const bool per_axis = s.robot && s.robot->controller_processes == ControllerProcesses::per_axis && s.axes.size() > 1;
  if (o.axes.empty() && per_axis && o.program == "doblab-controller") {
    usage_error(o.program.c_str(), "robot.controller_processes: per_axis: give --axes I (the one joint this controller "
                                   "serves), or set robot.controller_processes: one");
  }
  if (o.axes.empty()) return;
  const bool page = o.program == "doblab-monitor";
  if (o.program != "doblab-controller" && !page) usage_error(o.program.c_str(), "--axes is a controller's or a monitor's option");
  if (page && (!o.http || o.axes.size() != 1)) {
    usage_error(o.program.c_str(), "--axes I: the one joint the live page shows (with --http)");
  }
  if (!s.robot) usage_error(o.program.c_str(), "--axes: the scenario has one axis (no robot:)");
  if (o.axes.back() >= s.axes.size()) {
    usage_error(o.program.c_str(), "--axes: joint " + std::to_string(o.axes.back()) + " is not in the robot (axes 0-" +
                                       std::to_string(s.axes.size() - 1) + ")");
  }
  if (!page && s.robot->controller_processes == ControllerProcesses::per_axis && o.axes.size() != 1) {
    usage_error(o.program.c_str(), "--axes: robot.controller_processes: per_axis wants one joint per controller process");
  }
}
}  // namespace

Scenario load_node_scenario(const NodeOptions& o) {
  try {
    Scenario s = load_scenario(o.config, o.overrides);
    runtime::require_runnable_robot(s, o.program);
    check_axes_option(s, o);
    return s;
  } catch (const ConfigError& e) {
    std::cerr << o.program << ": config error: " << e.what() << "\n";
    std::exit(2);
  } catch (const std::exception& e) {  // filesystem_error, YAML::Exception, bad_alloc, …: still bad input
    std::cerr << o.program << ": config error: " << o.config << ": " << e.what() << "\n";
    std::exit(2);
  } catch (...) {
    std::cerr << o.program << ": config error: " << o.config << ": unexpected error while loading\n";
    std::exit(2);
  }
}

}  // namespace doblab::transport
