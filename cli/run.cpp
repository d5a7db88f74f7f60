// doblab run: the command line around the launcher library (launch/launcher.hpp): parses the
// options, launches, prints the run report from the monitor's summary.json (or the nodes' end
// records when no monitor recorded here) and maps the outcome to the exit code.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/latency_report.hpp"
#include "cli/run_calibration.hpp"
#include "core/base/json_file.hpp"
#include "launch/launcher.hpp"
#include "cli/options.hpp"
#include "launch/process.hpp"
#include "core/analysis/workspace.hpp"
#include "core/base/http_address.hpp"
#include "core/runtime/robot_plant.hpp"
#include "core/scenario/config.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/plant_engine.hpp"
#include "core/scenario/session.hpp"
#include "core/base/version.hpp"

namespace doblab::cli {

namespace {

const char* kRunHelp =
    "usage: doblab run CONFIG [--out DIR] [--force] [--set key.path=value]... [--kill NAME@TIME]...\n"
    "                  [--no-monitor] [--nodes LIST] [--run-id HEX] [--match-timeout S] [--timeout S]\n"
    "                  [--dashboard [PORT]] [--foxglove [ADDR:]PORT] [--standby] [--mcap FILE]\n"
    "                  [--profile]\n"
    "\n"
    "Runs the scenario as three processes over Fast DDS (loopback profile by default):\n"
    "doblab-plant, doblab-controller and doblab-monitor. Writes DIR/trajectory.csv, timing.csv,\n"
    "events.jsonl, summary.json and the nodes' logs; DIR defaults to <output.dir>/<name>-run.\n"
    "A DIR that holds a finished run is refused (exit 2, naming it) unless --force, which first\n"
    "removes doblab's files in it (and only those).\n"
    "\n"
    "  --kill NAME@TIME   kill node NAME (plant | controller | monitor) with SIGKILL at TIME s;\n"
    "                     controller@T and monitor@T add a controller_crash / monitor_crash entry\n"
    "                     to the fault timeline (deterministic in lockstep; see `faults:`)\n"
    "  --standby          run a hot-standby controller too (= --set controller.standby=true)\n"
    "  --no-monitor       run without the monitor (summary.json then holds only the nodes'\n"
    "                     end records; for benchmarks)\n"
    "  --nodes LIST       start only these nodes here (comma-separated: plant, controller,\n"
    "                     monitor); the others run elsewhere and join the same session\n"
    "  --run-id HEX       the session to join (default: a new one when the plant starts here,\n"
    "                     else the one live session on the domain)\n"
    "  --match-timeout S  how long each node waits for its peers (default 15)\n"
    "  --timeout S        bound on the whole run (default: duration-based)\n"
    "  --mcap FILE        also write the record as one MCAP file when the run has ended\n"
    "                     (doblab export RUN_DIR --mcap FILE, docs/interop.md)\n"
    "  --no-calibration   a realtime run starts without its calibration: by default the bare Fast DDS\n"
    "                     loop (doblab-pingpong) first exchanges every T_s for 0.25 s on this host and\n"
    "                     its overrun % is said before the run and next to the run's misses\n"
    "  --profile          each node's end record (summary.json: plant, controller, monitor_profile)\n"
    "                     says where each of its threads spent the loop's time: on CPU (user,\n"
    "                     kernel), runnable, asleep, context switches (docs/performance.md)\n"
    "  --dashboard [PORT] the monitor serves the live dashboard on 127.0.0.1:PORT (default 8050;\n"
    "                     0 = a free port); the URL is printed\n"
    "  --dashboard-axis I a robot's joint the live page shows (default 0; its decoupled loop's prediction)\n"
    "  --dashboard-linger S  after the run the page stays at its URL S seconds with the replay of\n"
    "                     the run directory, for a late visitor (default 60; 0: it ends with the run;\n"
    "                     Ctrl-C ends it sooner; the exit code stays the run's)\n"
    "  --foxglove [ADDR:]PORT  the monitor serves the run live over the Foxglove WebSocket protocol\n"
    "                     (127.0.0.1 unless ADDR; 0 = a free port, its URL is printed)\n"
    "Ctrl-C stops all nodes cleanly. Exit 1 if a node fails, naming it.\n";

void print_end_record_line(const std::string& prefix, const nlohmann::json& plant) {
  std::cout << prefix << " samples " << plant.value("samples", 0LL) << "   steps/s " << plant.value("steps_per_second", 0.0)
            << "   deadline misses " << plant.value("deadline_misses", 0LL) << "   watchdog trips "
            << plant.value("watchdog_trips", 0LL) << "\n";
}

// A robot without a monitor: each joint's end records (`axes`, in joint order), complete only
// with both of every joint; deterministic only if every joint's plant says so.
void add_joint_end_records(const Scenario& s, const LaunchResult& run, nlohmann::json& summary) {
  nlohmann::json axes = nlohmann::json::array(), missing = summary["missing"];
  bool complete = summary["complete"].get<bool>();
  for (std::uint32_t i = 0; i < s.axes.size(); ++i) {
    const auto p = run.plant_ends.find(i), c = run.controller_ends.find(i);
    const nlohmann::json plant = p == run.plant_ends.end() ? nlohmann::json() : p->second;
    const nlohmann::json controller = c == run.controller_ends.end() ? nlohmann::json() : c->second;
    const std::string axis = std::to_string(i);
    if (!plant.is_object()) missing.push_back(std::string("plant end record of axis ").append(axis));
    if (!controller.is_object()) missing.push_back(std::string("controller end record of axis ").append(axis));
    complete = complete && plant.is_object() && controller.is_object();
    const nlohmann::json d = runtime::determinism(s.mode, plant);
    if (summary["deterministic"].get<bool>() && !d["deterministic"].get<bool>()) summary.update(d);
    axes.push_back({{"axis", i}, {"plant", plant}, {"controller", controller}});
    if (plant.is_object()) print_end_record_line(std::string("  (no monitor) axis ").append(axis).append(":"), plant);
  }
  summary["axes"] = axes;
  summary["robot"] = to_string(s.robot->model);
  summary["complete"] = complete;
  summary["missing"] = missing;
}

// Without a monitor (or when it died) there is no trajectory: summary.json then holds the
// plant's and the controller's end records as they came over DDS, and says what is missing.
void write_summary_without_monitor(const Scenario& s, const std::string& dir, const LaunchResult& run,
                                   bool monitor_requested) {
  const nlohmann::json& plant = run.plant_end;
  const nlohmann::json& controller = run.controller_end;
  const std::string& run_id = run.run_id;
  nlohmann::json missing = nlohmann::json::array();
  if (monitor_requested) missing.push_back("trajectory.csv, timing.csv (the monitor died)");
  if (!plant.is_object()) missing.push_back("plant end record");
  if (!controller.is_object()) missing.push_back("controller end record");
  nlohmann::json summary{{"command", "run"},
                         {"monitor", false},
                         {"mode", to_string(s.mode)},
                         {"secure", s.network.security.enabled},
                         {"run_id", run_id},
                         {"version", version()},
                         {"complete", !monitor_requested && plant.is_object() &&
                                          controller.is_object()},
                         {"missing", missing},
                         {"scenario", scenario_json(s)},
                         {"plant", plant},
                         {"controller", controller}};
  summary.update(runtime::determinism(s.mode, plant));
  if (s.robot) add_joint_end_records(s, run, summary);
  write_json(dir + "/summary.json", summary);
  if (s.robot) return;
  if (plant.is_object()) print_end_record_line("  (no monitor)", plant);
}

// A robot's summary.json: each joint's figures (its decoupled loop at M_ii of the initial
// configuration), then the run's verdicts.
void print_robot_report(const Scenario& s, const nlohmann::json& j) {
  const nlohmann::json& axes = j["axes"];
  for (std::size_t i = 0; i < s.axes.size() && i < axes.size(); ++i) {
    const Scenario model = analysis::decoupled_joint(s, i, analysis::joint_range(s, i).inertia_initial);
    std::cout << "axis " << i << " (predicted at M_ii of the initial configuration):\n"
              << human_summary(model, summary_from_json(axes[i]));
    const nlohmann::json& t = axes[i]["timing"];
    const nlohmann::json& lat = t["command_latency_us"];
    char buf[256];
    std::snprintf(buf, sizeof buf, "  latency state->command (us): p50 %.1f  p99 %.1f  max %.1f   deadline misses %lld (%.3f %%)\n",
                  lat.value("p50", 0.0), lat.value("p99", 0.0), lat.value("max", 0.0),
                  static_cast<long long>(t.value("deadline_misses", 0LL)), t.value("deadline_miss_pct", 0.0));
    std::cout << buf;
  }
  if (s.mode == TimingMode::realtime) {
    std::cout << "  (the prediction at the measured loop delay is one axis's so far: each joint's latency is above)\n";
  }
  if (j.value("deterministic", true) == false) {
    const auto& why = j["nondeterministic_reason"];
    std::cout << "  NOT deterministic: " << (why.is_string() ? why.get<std::string>() : "(no reason recorded)") << "\n";
  }
  std::cout << "run: " << j["observed"].value("classification", std::string("unknown")) << " (the worst axis, "
            << j["observed"].value("axis", 0) << "); record " << (j.value("complete", false) ? "complete" : "INCOMPLETE")
            << ", " << j["record"].value("rows", 0LL) << " rows of " << s.axes.size() << " joints\n";
}

void print_report(const Scenario& s, const std::string& dir) {
  std::ifstream in(dir + "/summary.json");
  if (!in) {
    std::cout << "  (no summary.json written)\n";
    return;
  }
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) return;
  if (s.robot) return print_robot_report(s, j);
  const Summary sum = summary_from_json(j);
  std::cout << human_summary(s, sum);
  if (s.mode == TimingMode::lockstep && j.value("deterministic", true) == false) {
    const auto& why = j["nondeterministic_reason"];
    std::cout << "  NOT deterministic: " << (why.is_string() ? why.get<std::string>() : "(no reason recorded)") << "\n";
  }
  const auto& t = j["timing"];
  const auto& lat = t["command_latency_us"];
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "  latency state->command (us): p50 %.1f  p90 %.1f  p99 %.1f  p99.9 %.1f  max %.1f\n"
                "  deadline misses %lld (%.3f %%)   rejected samples %lld   watchdog trips %lld\n",
                lat.value("p50", 0.0), lat.value("p90", 0.0), lat.value("p99", 0.0), lat.value("p99_9", 0.0),
                lat.value("max", 0.0), static_cast<long long>(t.value("deadline_misses", 0LL)),
                t.value("deadline_miss_pct", 0.0), static_cast<long long>(t.value("rejected_samples", 0LL)),
                static_cast<long long>(t.value("watchdog_trips", 0LL)));
  std::cout << buf;
  if (t.contains("late_fraction")) {  // realtime: the figure above counts every applied command
    nlohmann::json on_time = t.value("command_latency_on_time_us", nlohmann::json::object());
    if (!on_time.is_object()) on_time = nlohmann::json::object();
    std::snprintf(buf, sizeof buf,
                  "  late commands %lld (%.1f %% of those applied, counted above); on time only (censored): "
                  "p50 %.1f  p99 %.1f  max %.1f\n",
                  static_cast<long long>(t.value("commands_late", 0LL)), 100.0 * t.value("late_fraction", 0.0),
                  on_time.value("p50", 0.0), on_time.value("p99", 0.0), on_time.value("max", 0.0));
    std::cout << buf;
  }
  // -1: the plant's end record never came (a killed plant), so its count is unknown.
  const long long received = t.value("samples_received", 0LL), published = t.value("samples_published", -1LL);
  std::cout << "  telemetry samples received " << received
            << (published < 0 ? std::string(" (published: unknown, the plant's end record is missing)")
                              : " of " + std::to_string(published) + " published")
            << "\n";
}

}  // namespace

// A free TCP port on 127.0.0.1 (bound, read back, released) for `--dashboard 0`.
// Binds 127.0.0.1:port (0 = any) and returns the port bound, or -1 when it is taken; the socket
// is closed again (SO_REUSEADDR as the server's: a listener makes it fail, a TIME_WAIT does not).
int bind_local_port(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const int yes = 1;
  if (fd >= 0) ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  socklen_t len = sizeof addr;
  const bool ok = fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0;
  if (fd >= 0) ::close(fd);
  return ok ? ntohs(addr.sin_port) : -1;
}

int free_local_port() {
  const int port = bind_local_port(0);
  if (port < 0) throw std::runtime_error("--dashboard 0: no free port on 127.0.0.1");
  return port;
}

namespace {

// --dashboard [PORT]: the value is optional, so it is taken out before the common parser.
Args take_dashboard_flag(const Args& args_in, std::optional<int>& dashboard_port) {
  Args args;
  for (std::size_t i = 0; i < args_in.size(); ++i) {
    if (args_in[i] != "--dashboard") {
      args.push_back(args_in[i]);
      continue;
    }
    dashboard_port = 8050;
    if (i + 1 < args_in.size() && !args_in[i + 1].empty() &&
        args_in[i + 1].find_first_not_of("0123456789") == std::string::npos) {
      const std::string& v = args_in[++i];
      if (v.size() > 5 || std::stoi(v) > 65535) throw UsageError("--dashboard: PORT must be in [0, 65535], got '" + v + "'");
      dashboard_port = std::stoi(v);
    }
  }
  return args;
}

// --kill NAME@TIME, each checked against the scenario's duration.
std::vector<KillAt> parse_kills(const std::vector<std::string>& rest, const Scenario& s) {
  std::vector<KillAt> kills;
  for (std::size_t i = 0; i + 1 < rest.size(); ++i) {
    if (rest[i] != "--kill") continue;
    const std::string spec = rest[i + 1];
    const auto at = spec.find('@');
    const std::string name = spec.substr(0, at);
    if (spec.find_first_of(" \t\n\r\v\f") != std::string::npos) {
      throw UsageError("--kill: expected NAME@TIME without spaces, got '" + spec + "'");
    }
    if (at == std::string::npos || (name != "plant" && name != "controller" && name != "monitor")) {
      throw UsageError("--kill: expected NAME@TIME with NAME plant | controller | monitor, got '" + spec + "'");
    }
    const double time = parse_double("--kill", spec.substr(at + 1));
    if (time < 0.0 || time > s.duration) {
      throw UsageError("--kill: TIME must be in [0, duration = " + std::to_string(s.duration) + "] s, got '" + spec + "'");
    }
    kills.push_back({name, time, spec});
  }
  return kills;
}

// --nodes a,b: a subset of plant,controller,monitor, each once.
std::vector<std::string> parse_nodes(const std::string& nodes) {
  std::vector<std::string> out;
  std::stringstream list(nodes);
  for (std::string n; std::getline(list, n, ',');) {
    if (n != "plant" && n != "controller" && n != "monitor") {
      throw UsageError("--nodes: expected a comma-separated subset of plant,controller,monitor, got '" + nodes + "'");
    }
    if (std::find(out.begin(), out.end(), n) != out.end()) {
      throw UsageError("--nodes: '" + n + "' named twice in '" + nodes + "'");
    }
    out.push_back(n);
  }
  if (out.empty()) throw UsageError("--nodes: expected at least one node");
  if (nodes.back() == ',') throw UsageError("--nodes: a trailing comma in '" + nodes + "'");
  return out;
}

// --kill controller@T and monitor@T are shortcuts for a controller_crash / monitor_crash entry
// of the fault timeline (deterministic in lockstep); --kill plant@T stays a plain SIGKILL. The
// scenario is loaded again with the entries added; an entry the timeline refuses is named as
// the --kill the user wrote.
void fold_kill_shortcuts(ScenarioArgs& a, Scenario& s, LaunchRequest& req) {
  nlohmann::json added = runtime::resolved_scenario(s)["faults"];
  const std::size_t written = added.size();
  std::vector<std::string> shortcuts;  // "controller@0.006" as written, per added entry
  for (auto it = req.kills.begin(); it != req.kills.end();) {
    if (it->node == "plant") {
      ++it;
      continue;
    }
    added.push_back({{"kind", it->node + "_crash"}, {"at", it->time}});
    shortcuts.push_back(it->spec);
    it = req.kills.erase(it);
  }
  if (added.size() == written) return;
  a.overrides.push_back("faults=" + added.dump());  // JSON is YAML flow; passed as one argv item
  try {
    s = load_scenario(a.config, a.overrides);
  } catch (const ConfigError& e) {
    // "--set faults: faults[N].at: why": the user wrote --kill, not that --set.
    const std::string what = e.what();
    std::size_t n = 0;
    if (std::sscanf(what.c_str(), "--set faults: faults[%zu]", &n) == 1 && n >= written && n - written < shortcuts.size()) {
      const std::size_t colon = what.find(": ", what.find(']'));
      throw UsageError("--kill " + shortcuts[n - written] + ": " + (colon == std::string::npos ? what : what.substr(colon + 2)));
    }
    throw;
  }
  req.overrides = a.overrides;
}

// The nodes started here, the --kill shortcuts folded into the timeline, and what they need.
void parse_nodes_and_faults(ScenarioArgs& a, Scenario& s, LaunchRequest& req) {
  req.kills = parse_kills(a.rest, s);
  req.expect_monitor = !has_flag(a.rest, "--no-monitor");
  if (const auto nodes = flag_value(a.rest, "--nodes")) req.nodes = parse_nodes(*nodes);
  if (!req.expect_monitor) req.nodes.erase(std::remove(req.nodes.begin(), req.nodes.end(), "monitor"), req.nodes.end());
  for (const auto& k : req.kills) {  // (--kill plant@T: the others are timeline entries now)
    if (std::find(req.nodes.begin(), req.nodes.end(), k.node) == req.nodes.end()) {
      throw UsageError("--kill " + k.node + "@...: doblab-" + k.node + " is not started here" +
                       (k.node == "monitor" && !req.expect_monitor ? " (--no-monitor)" : ""));
    }
  }
  fold_kill_shortcuts(a, s, req);
  for (const Fault& f : s.faults.faults) {
    if ((f.kind == FaultKind::monitor_crash || f.kind == FaultKind::monitor_restart) && !req.expect_monitor) {
      throw UsageError(std::string("faults: ") + to_string(f.kind) + " needs the monitor (drop --no-monitor)");
    }
  }
}

// --run-id, --match-timeout, --timeout and the run directory.
void parse_session_and_bounds(const ScenarioArgs& a, const Scenario& s, LaunchRequest& req) {
  if (const auto id = flag_value(a.rest, "--run-id")) {
    req.run_id = runtime::parse_run_id(*id);
    if (!req.run_id) throw UsageError("--run-id: expected 1-16 hex digits, not all zero, got '" + *id + "'");
  }
  req.match_timeout = flag_value(a.rest, "--match-timeout")
                          ? parse_double("--match-timeout", *flag_value(a.rest, "--match-timeout"))
                          : 15.0;
  if (!(req.match_timeout > 0.0 && req.match_timeout <= 3600.0)) {
    throw UsageError("--match-timeout: expected seconds in (0, 3600]");
  }
  const double default_timeout = 3 * req.match_timeout + 30.0 +
                                 (s.mode == TimingMode::realtime ? s.duration : static_cast<double>(s.samples()) / 500.0);
  req.timeout = flag_value(a.rest, "--timeout") ? parse_double("--timeout", *flag_value(a.rest, "--timeout"))
                                                : default_timeout;
  if (!(req.timeout > 0.0)) throw UsageError("--timeout: expected seconds > 0");
  req.dir = a.out.value_or(s.output_dir + "/" + s.name + "-run");
}

// --dashboard: the monitor started here serves the page.
void add_dashboard(std::optional<int> port, LaunchRequest& req) {
  if (!port) return;
  if (std::find(req.nodes.begin(), req.nodes.end(), "monitor") == req.nodes.end()) {
    throw UsageError("--dashboard needs the monitor here (it serves the page): drop --no-monitor, or add monitor to --nodes");
  }
  if (*port == 0) port = free_local_port();
  // A taken port is said before anything starts (else the URL would show someone else's page).
  if (bind_local_port(*port) < 0) {
    throw UsageError("--dashboard " + std::to_string(*port) + ": 127.0.0.1:" + std::to_string(*port) +
                     " is taken by another process: choose another port, or --dashboard 0 for a free one");
  }
  req.monitor_args.insert(req.monitor_args.end(), {"--http", "127.0.0.1:" + std::to_string(*port)});
  if (req.dashboard_axis) req.monitor_args.insert(req.monitor_args.end(), {"--axes", std::to_string(*req.dashboard_axis)});
  req.dashboard_port = *port;  // the launcher prints the URL once the monitor serves it
}

// --dashboard-axis I: the joint of a robot the live page shows (default 0).
void dashboard_axis(const Scenario& s, const ScenarioArgs& a, bool dashboard, LaunchRequest& req) {
  const auto v = flag_value(a.rest, "--dashboard-axis");
  if (!v) return;
  if (!dashboard) throw UsageError("--dashboard-axis needs --dashboard (it picks the joint that page shows)");
  if (!s.robot) throw UsageError("--dashboard-axis: the scenario has one axis (no robot:)");
  req.dashboard_axis = joint_option("--dashboard-axis", *v);
  if (*req.dashboard_axis >= s.axes.size()) {
    throw UsageError("--dashboard-axis: joint " + *v + " is not in the robot (axes 0-" + std::to_string(s.axes.size() - 1) + ")");
  }
}

// --dashboard-linger S (with --dashboard only): seconds in [0, 86400], default 60.
double dashboard_linger(const ScenarioArgs& a, bool dashboard) {
  const auto v = flag_value(a.rest, "--dashboard-linger");
  if (!v) return 60.0;
  if (!dashboard) throw UsageError("--dashboard-linger needs --dashboard (it keeps that page up after the run)");
  const double s = parse_double("--dashboard-linger", *v);
  if (!(s >= 0.0 && s <= 86400.0)) throw UsageError("--dashboard-linger: expected seconds in [0, 86400], got '" + *v + "'");
  return s;
}

// A realtime run of one axis whose plant and controller start here is calibrated first (unless
// --no-calibration): cli/run_calibration.hpp.
std::optional<nlohmann::json> calibrate(const Scenario& s, const LaunchRequest& req, const ScenarioArgs& a) {
  if (s.mode != TimingMode::realtime || s.robot || !req.starts("plant") || !req.starts("controller") ||
      has_flag(a.rest, "--no-calibration")) {
    return std::nullopt;
  }
  std::string why;
  auto c = calibrate_host(s, why);
  if (c) {
    std::cout << "doblab run: " << calibration_line(s, *c) << std::endl;
  } else {
    std::cerr << "doblab run: calibration skipped: " << why << "\n";
  }
  return c;
}

// The run's deadline misses (summary.json) next to the calibration's overruns.
void report_calibration(const std::optional<nlohmann::json>& c, const std::string& dir) {
  if (!c) return;
  const JsonFile f = read_json_object_file(dir + "/summary.json");
  if (f.error || !f.value.contains("timing") || !f.value["timing"].is_object()) return;
  const nlohmann::json& pct = f.value["timing"].value("deadline_miss_pct", nlohmann::json());
  if (pct.is_number()) std::cout << calibration_comparison(*c, pct.get<double>());
}

// After the run, the page's URL serves the run directory's replay (doblab dashboard DIR) for
// `linger` s: a visitor who comes late sees the whole run, not "connection refused". The
// monitor's server has stopped with the monitor, so the port is free again.
void linger_with_replay(const LaunchRequest& req, double linger) {
  if (!req.dashboard_port || linger <= 0.0 || !std::filesystem::exists(req.dir + "/trajectory.csv")) return;
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%g", linger);
  std::cout << "doblab run: the page stays up " << seconds
            << " s with the replay of this run (--dashboard-linger S; Ctrl-C ends it)" << std::endl;
  int rc = 2;
  try {
    Args args{req.dir, "--http", "127.0.0.1:" + std::to_string(*req.dashboard_port), "--timeout", seconds};
    if (req.dashboard_axis) args.insert(args.end(), {"--axis", std::to_string(*req.dashboard_axis)});
    rc = cmd_dashboard(args);
  } catch (const std::exception& e) {
    std::cerr << "doblab run: " << e.what() << "\n";
  }
  if (rc != 0) std::cerr << "doblab run: warning: the replay could not be served (above); the run's result stands\n";
}

// --foxglove [ADDR:]PORT: the monitor serves the run over the Foxglove WebSocket protocol
// (docs/interop.md) and says its URL; a bad address is refused here, before anything starts.
void add_foxglove(const std::string& where, LaunchRequest& req) {
  if (std::find(req.nodes.begin(), req.nodes.end(), "monitor") == req.nodes.end()) {
    throw UsageError("--foxglove needs the monitor here (it serves the feed): drop --no-monitor, or add monitor to --nodes");
  }
  try {
    parse_http_address(where);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--foxglove: ") + e.what());
  }
  req.monitor_args.insert(req.monitor_args.end(), {"--foxglove", where});
}

// What the run did: the nodes' ends, the record's report (or the summary written without the
// monitor), the longest command gap, the session.
void report_run(const Scenario& s, const LaunchRequest& req, LaunchResult& run) {
  std::cout << "doblab run: nodes finished:";
  for (const auto& n : run.nodes) {
    std::cout << " " << n.name << "=" << n.describe() << (n.killed_by_fault ? " (killed by a fault)" : "");
  }
  std::cout << "\n";
  const NodeOutcome* monitor = run.node("monitor");
  const bool monitor_ok = monitor && WIFEXITED(monitor->status) && std::filesystem::exists(req.dir + "/summary.json");
  if (monitor_ok) {
    print_report(s, req.dir);
    if (s.mode == TimingMode::realtime && !s.robot) report_measured_latency_prediction(s, req.dir, std::cout);
  } else {
    write_summary_without_monitor(s, req.dir, run, monitor != nullptr);
    if (monitor) std::cout << "  the monitor died: summary.json says complete: false and what is missing\n";
  }
  if (run.plant_end.is_object() && run.plant_end.contains("longest_command_gap")) {
    const auto& g = run.plant_end["longest_command_gap"];
    if (g.value("samples", 0LL) > 0) {
      std::cout << "  longest gap without a valid command: " << g.value("samples", 0LL) << " samples ("
                << 1e3 * g.value("seconds", 0.0) << " ms) from t=" << static_cast<double>(g.value("from_k", 0LL)) * s.sample_time
                << " s" << (s.controller.standby ? " (hot-standby takeover included)" : "") << "\n";
    }
  }
  std::cout << "  session " << run.run_id << "\n";
  // A node killed by --kill is a fault the user asked for, but the record of that run is
  // incomplete when it was the monitor: exit 1 so that scripts notice.
  if (!run.failure && monitor && !monitor_ok) run.failure = "doblab-monitor died: the record is incomplete";
}

// 0, or the failure said with the failed nodes' log tails: 130 interrupted; 2 a node refused its
// input (a DDS profile or security file, a session mismatch); 3 a node's peers never appeared; 1.
int exit_code(const LaunchRequest& req, const LaunchResult& run) {
  if (!run.failure) return 0;
  std::cerr << "doblab run: FAILED: " << *run.failure << "\n";
  for (const auto& n : run.nodes) {
    if (n.name != "monitor" && !n.exited_ok()) {
      std::cerr << "--- " << n.name << ".log (tail) ---\n" << tail_of_file(req.dir + "/" + n.name + ".log", 1500) << "\n";
    }
  }
  const auto exited = [&](int code) {
    return std::any_of(run.nodes.begin(), run.nodes.end(), [code](const NodeOutcome& n) {
      return !n.killed_by_fault && WIFEXITED(n.status) && WEXITSTATUS(n.status) == code;
    });
  };
  return run.interrupted ? 130 : exited(2) ? 2 : exited(3) ? 3 : 1;
}

}  // namespace

namespace {
// What a robot's run does not do yet (docs/design.md §12): process faults (--kill).
void refuse_for_robot(const Scenario& s, const LaunchRequest& req) {
  if (!s.robot || req.kills.empty()) return;
  throw UsageError("doblab run: --kill is one axis's so far; a robot (" + std::to_string(s.axes.size()) +
                   " axes) runs without process faults (docs/design.md §12)");
}
}  // namespace

int cmd_run(const Args& args_in) {
  std::optional<int> dashboard_port;
  ScenarioArgs a = parse_scenario_args(take_dashboard_flag(args_in, dashboard_port),
                                       {"--kill", "--match-timeout", "--timeout", "--nodes", "--run-id", "--mcap", "--foxglove",
                                        "--dashboard-linger", "--dashboard-axis"},
                                       {"--no-monitor", "--standby", "--profile", "--no-calibration"});
  if (a.help) {
    std::cout << kRunHelp;
    return 0;
  }
  if (has_flag(a.rest, "--standby")) a.overrides.push_back("controller.standby=true");
  Scenario s = load_scenario(a.config, a.overrides);
  runtime::require_runnable_robot(s, "doblab run");
  for (const std::string& n : plausibility_notes(s)) std::cerr << "doblab run: note: " << n << "\n";
  LaunchRequest req;
  req.config = a.config;
  req.overrides = a.overrides;
  req.force = a.force;
  req.profile = has_flag(a.rest, "--profile");
  parse_nodes_and_faults(a, s, req);
  parse_session_and_bounds(a, s, req);
  refuse_for_robot(s, req);
  const double linger = dashboard_linger(a, dashboard_port.has_value());  // refused before anything is said
  dashboard_axis(s, a, dashboard_port.has_value(), req);
  std::cout << "doblab run: " << s.name << " (" << to_string(s.mode) << ", T_s=" << s.sample_time << " s, "
            << s.samples() << " samples, domain " << s.network.domain
            << (s.network.security.enabled ? ", secure: DDS Security" : ", unsecured") << ") -> " << req.dir << "\n";
  add_dashboard(dashboard_port, req);
  if (const auto fox = flag_value(a.rest, "--foxglove")) add_foxglove(*fox, req);
  const auto calibration = calibrate(s, req, a);
  LaunchResult run = launch(s, req);
  report_run(s, req, run);
  report_calibration(calibration, req.dir);
  int rc = exit_code(req, run);
  if (const auto mcap = flag_value(a.rest, "--mcap"); mcap && rc == 0) rc = write_mcap(req.dir, *mcap, "doblab run");
  linger_with_replay(req, linger);
  return rc;
}

}  // namespace doblab::cli
