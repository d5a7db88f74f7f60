// `doblab dashboard RUN_DIR...`: serves recorded run directories on the dashboard page (docs/design.md
// §9), several overlaid; read-only, bound to 127.0.0.1 unless --http names another address.
#include <signal.h>

#include <cerrno>
#include <ctime>
#include <iostream>
#include <optional>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/scenario/config.hpp"
#include "dashboard/assets.hpp"
#include "dashboard/replay.hpp"
#include "dashboard/run_reader.hpp"
#include "dashboard/server.hpp"

namespace doblab::cli {

static const char* kDashboardHelp =
    "usage: doblab dashboard RUN_DIR [RUN_DIR...] [--http [ADDR:]PORT] [--config CONFIG]\n"
    "                        [--axis I] [--max-points N] [--timeout S]\n"
    "\n"
    "Serves the recorded runs (doblab simulate|run output directories) on the dashboard page,\n"
    "overlaid: q_ref and q with the linear model's prediction, error, current commanded and\n"
    "applied, tau_dis and its estimate, deadline misses / drops over time, watchdog state, latency\n"
    "histogram, rejections by reason, events and faults in lanes (markers for the kinds ticked),\n"
    "predicted poles and verdict.\n"
    "Read-only. Prints its URL; Ctrl-C stops it.\n"
    "\n"
    "  --http [ADDR:]PORT  where to listen (default 127.0.0.1:8050; PORT 0 = any free port)\n"
    "  --config CONFIG     scenario for the prediction of runs whose directory has no\n"
    "                      scenario.resolved.yaml (default: loop parameters from summary.json,\n"
    "                      verdict only, no predicted response)\n"
    "  --axis I            a run of several axes (robot:): show joint I (its rows, figures and\n"
    "                      its decoupled loop's prediction at the initial configuration)\n"
    "  --max-points N      samples per run sent to the page (M4 decimation of every series; default 20000)\n"
    "  --timeout S         stop serving after S seconds (default: until Ctrl-C)\n";

int cmd_dashboard(const Args& args) {
  std::vector<std::string> dirs;
  std::string http = "127.0.0.1:8050";
  std::optional<std::string> config;
  std::vector<std::string> overrides;
  double max_points = 20000, timeout = -1;
  std::optional<std::size_t> axis;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&] {
      if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kDashboardHelp;
      return 0;
    } else if (a == "--http") {
      http = value();
    } else if (a == "--config") {
      config = value();
    } else if (a == "--set") {
      overrides.push_back(value());
    } else if (a == "--axis") {
      axis = joint_option(a, value());
    } else if (a == "--max-points") {
      max_points = parse_double(a, value());
      if (max_points < 3 || max_points > 1e7) throw UsageError("--max-points: expected a number in [3, 1e7]");
    } else if (a == "--timeout") {
      timeout = parse_double(a, value());
      if (timeout <= 0) throw UsageError("--timeout: expected a number of seconds > 0");
    } else if (a.rfind("-", 0) == 0) {
      throw UsageError("unknown option '" + a + "'");
    } else {
      dirs.push_back(a);
    }
  }
  if (dirs.empty()) throw UsageError("missing RUN_DIR (a directory written by doblab simulate or run)");
  std::pair<std::string, int> addr;
  try {
    addr = dashboard::parse_http_address(http);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--http: ") + e.what());
  }
  std::optional<Scenario> scenario;
  if (config) scenario = load_scenario(*config, overrides);
  if (scenario) require_one_axis(*scenario, "doblab dashboard");

  dashboard::ServerOptions so;
  so.address = addr.first;
  so.port = addr.second;
  dashboard::DashboardServer server(so);
  for (const auto& d : dirs) {
    try {
      const auto run = dashboard::read_run_directory(d, axis);
      std::optional<Scenario> s = run.scenario ? run.scenario : scenario;
      server.add_run(dashboard::replay_payload(run, static_cast<std::size_t>(max_points), s));
      std::cerr << "doblab dashboard: " << d << ": " << run.points.size() << " samples, " << run.events.size()
                << " events" << (run.has_timing ? ", timing" : "") << "\n";
      if (!run.scenario_error.empty()) {
        std::cerr << "doblab dashboard: warning: " << run.scenario_error << " (prediction from summary.json"
                  << (scenario ? " and --config" : "") << ")\n";
      }
    } catch (const dashboard::RunDirError& e) {
      std::cerr << "doblab dashboard: " << e.what() << "\n";
      return 2;
    }
  }

  // Signals are taken synchronously by this thread; the server threads inherit the blocked mask.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  try {
    server.start();
  } catch (const std::runtime_error& e) {
    std::cerr << "doblab dashboard: --http " << http << ": " << e.what() << "\n";
    return 2;
  }
  std::cout << "doblab dashboard: serving " << dirs.size() << " run" << (dirs.size() > 1 ? "s" : "") << " at "
            << server.url() << " (read-only; " << dashboard::embedded_bytes() << " bytes of page; Ctrl-C stops)"
            << std::endl;
  const double step = 0.5;
  for (double waited = 0.0; timeout < 0 || waited < timeout; waited += step) {
    timespec ts{0, static_cast<long>(step * 1e9)};
    const int sig = sigtimedwait(&set, nullptr, &ts);
    if (sig == SIGINT || sig == SIGTERM) break;
  }
  server.stop();
  return 0;
}

}  // namespace doblab::cli
