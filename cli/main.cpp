// doblab: the user's front door — simulate | run | analyze | design | bench | demo.
#include <cstring>
#include <iostream>
#include <map>
#include <new>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/base/atomic_file.hpp"
#include "core/scenario/config.hpp"
#include "core/base/utf8.hpp"
#include "core/base/version.hpp"
#include "transport/participant.hpp"

namespace {

const char* kHelp =
    "doblab — a laboratory for digital disturbance-observer motion control over DDS\n"
    "\n"
    "usage: doblab COMMAND [options]\n"
    "\n"
    "commands:\n"
    "  simulate CONFIG   run a scenario in one process (the reference result)\n"
    "  run CONFIG        run plant, controller and monitor as processes over Fast DDS\n"
    "  analyze CONFIG    discrete-time stability and robustness analysis of a scenario\n"
    "  design ...        largest DOb bandwidth and nominal-inertia range meeting Eq. 13/14\n"
    "  sweep CONFIG      predict, then observe, over a grid of config keys (stability maps)\n"
    "  bench             benchmarks against a bare Fast DDS baseline\n"
    "  demo              the paper's Fig. 6 regulation case, end to end\n"
    "  runs [--domain N] the doblab sessions alive on a DDS domain\n"
    "  profile ...       write a Fast DDS host profile for nodes on several hosts\n"
    "  discovery-server  run the Fast DDS Discovery Server those profiles can point at\n"
    "  dashboard RUN...  serve recorded runs on the dashboard page (overlaid)\n"
    "  plot RUN... --out FILE  the dashboard's panels as a PNG or PDF (matplotlib)\n"
    "  check SCENARIO|DIR...  run scenarios and check their expect: blocks\n"
    "  export RUN_DIR --mcap FILE  a recorded run as MCAP (Foxglove, PlotJuggler)\n"
    "  scenarios         the shipped scenarios, the names they run by and what each shows\n"
    "\n"
    "`doblab COMMAND --help` describes each command; `doblab --version` prints the version.\n"
    "Exit codes: 0 ok, 1 failure (a node died, a record is incomplete), 2 bad input, 3 peers never\n"
    "appeared, 130 interrupted.\n";


// Every exception ends here with one clear line: 2 for bad input (usage, config), 1 for
// everything else (a failed write, a node that died, out of memory, a bug).
int run_command(int argc, char** argv) {
  using namespace doblab::cli;
  const std::map<std::string, int (*)(const Args&)> commands{
      {"simulate", cmd_simulate}, {"run", cmd_run},     {"analyze", cmd_analyze},
      {"design", cmd_design},     {"bench", cmd_bench}, {"demo", cmd_demo},
      {"runs", cmd_runs},         {"sweep", cmd_sweep},     {"profile", cmd_profile},
      {"dashboard", cmd_dashboard}, {"plot", cmd_plot}, {"check", cmd_check},
      {"export", cmd_export}, {"scenarios", cmd_scenarios}, {"discovery-server", cmd_discovery_server}};
  if (argc == 2 && !std::strcmp(argv[1], "--version")) {
    std::cout << "doblab " << doblab::version() << "\n";
    return 0;
  }
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    std::cout << kHelp;
    return argc < 2 ? 2 : 0;
  }
  const auto it = commands.find(argv[1]);
  if (it == commands.end()) {
    std::cerr << "doblab: unknown command '" << doblab::printable(argv[1]) << "'\n\n" << kHelp;
    return 2;
  }
  const Args args(argv + 2, argv + argc);
  return it->second(args);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc >= 2 ? "doblab " + doblab::printable(argv[1]) : "doblab";
  try {
    return run_command(argc, argv);
  } catch (const doblab::cli::UsageError& e) {
    std::cerr << cmd << ": " << e.what() << " (see " << cmd << " --help)\n";
    return 2;
  } catch (const doblab::ConfigError& e) {
    std::cerr << cmd << ": config error: " << e.what() << "\n";
    return 2;
  } catch (const doblab::transport::ProfileError& e) {  // a bad DDS profile or DDS Security file
    std::cerr << cmd << ": error: " << doblab::printable(e.what()) << "\n";
    return 2;
  } catch (const doblab::transport::NoPeerError& e) {  // no session or peer appeared in time
    std::cerr << cmd << ": error: " << doblab::printable(e.what()) << "\n";
    return 3;
  } catch (const doblab::OutputError& e) {
    std::cerr << cmd << ": error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << cmd << ": error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << cmd << ": error: " << doblab::printable(e.what()) << "\n";
    return 1;
  } catch (...) {
    std::cerr << cmd << ": error: unexpected exception\n";
    return 1;
  }
}
