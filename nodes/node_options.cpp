#include "nodes/node_options.hpp"

#include <cstdlib>
#include <iostream>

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
                   "       [--run-id HEX] [--parent PID] [--no-monitor] [--http [ADDR:]PORT] [--resume]\n\n"
                   "  --run-id HEX  the session to own (plant) or join (controller, monitor); without it\n"
                   "                the plant makes one and the others join the one live session\n"
                   "  --parent PID  (set by doblab run) stop when that process is gone\n"
                   "  --http [ADDR:]PORT  (monitor) serve the live dashboard, 127.0.0.1 unless ADDR\n"
                   "  --warm-start FILE   (controller) start from this checkpoint (set by doblab run)\n"
                   "  --standby           (controller) run as the hot standby (set by doblab run)\n"
                   "  --resume            (monitor) a restart: reopen --out's record (trajectory.csv,\n"
                   "                      timing.csv, events.jsonl), drop a torn last line, append after it\n\n"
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
    } else if (a == "--http") {  // checked here, before the node waits for a session
      o.http = value();
      try {
        parse_http_address(*o.http);
      } catch (const std::invalid_argument& e) {
        usage_error(program, std::string("--http: ") + e.what());
      }
    } else if (a == "--warm-start") {
      o.warm_start = value();
      if (const auto why = regular_file_problem(*o.warm_start)) usage_error(program, "--warm-start " + *o.warm_start + ": " + *why);
    } else if (a == "--standby") {
      o.standby = true;
    } else if (a == "--resume") {
      o.resume = true;
    } else {
      usage_error(program, "unknown argument '" + a + "'");
    }
  }
  if (o.config.empty()) usage_error(program, "missing --config FILE");
  return o;
}

Scenario load_node_scenario(const NodeOptions& o) {
  try {
    Scenario s = load_scenario(o.config, o.overrides);
    require_one_axis(s, o.program);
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
