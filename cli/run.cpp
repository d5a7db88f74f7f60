// doblab run: the launcher. Spawns doblab-monitor, doblab-controller and doblab-plant on the
// scenario, injects --kill faults at simulated times, stops everything on Ctrl-C or when a child
// dies unexpectedly (naming it), leaves no orphan and no shared-memory segment behind, and prints
// the run report from the monitor's summary.json.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "cli/process.hpp"
#include "core/config.hpp"
#include "core/install_layout.hpp"
#include "core/run_identity.hpp"
#include "core/run_output.hpp"
#include "core/runtime/session.hpp"
#include "core/version.hpp"
#include "transport/launcher_link.hpp"

namespace doblab::cli {

namespace {

const char* kRunHelp =
    "usage: doblab run CONFIG [--out DIR] [--set key.path=value]... [--kill NAME@TIME]...\n"
    "                  [--no-monitor] [--match-timeout S] [--timeout S]\n"
    "\n"
    "Runs the scenario as three processes over Fast DDS (loopback profile by default):\n"
    "doblab-plant, doblab-controller and doblab-monitor. Writes DIR/trajectory.csv, timing.csv,\n"
    "events.jsonl, summary.json and the nodes' logs; DIR defaults to <output.dir>/<name>-run.\n"
    "\n"
    "  --kill NAME@TIME   kill node NAME (plant | controller | monitor) with SIGKILL when the\n"
    "                     simulated time reaches TIME s (e.g. controller@0.3 trips the watchdog)\n"
    "  --no-monitor       run without the monitor (summary.json then holds only the nodes'\n"
    "                     end records; for benchmarks)\n"
    "  --match-timeout S  how long each node waits for its peers (default 15)\n"
    "  --timeout S        bound on the whole run (default: duration-based)\n"
    "Ctrl-C stops all nodes cleanly. Exit 1 if a node fails, naming it.\n";

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  bool killed_by_us = false;  // --kill fault or shutdown
  bool killed_by_fault = false;  // --kill
  int status = 0;
};

struct KillAt {
  std::string name;
  double time;
  bool done = false;
};

// The nodes are the launcher's siblings, installed or in the build tree.
std::string bin_dir() { return doblab::bin_dir().string(); }

std::string describe(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "signal " + std::to_string(sig) + " (" + (strsignal(sig) ? strsignal(sig) : "?") + ")";
  }
  return "status " + std::to_string(status);
}

// Removes Fast DDS shared-memory segments that no live process uses (left by killed nodes).
void clean_shared_memory() {
  const pid_t pid = spawn_process("/usr/bin/fastdds", {"shm", "clean"}, "/dev/null", "/dev/null");
  for (int i = 0; i < 500; ++i) {
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

std::vector<std::string> datasharing_segments() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fast_datasharing_", 0) == 0) out.push_back(name);
  }
  return out;
}

bool mapped_by_any_process(const std::string& name) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    std::ifstream maps(e.path() / "maps");
    std::string line;
    while (maps && std::getline(maps, line)) {
      if (line.find(name) != std::string::npos) return true;
    }
  }
  return false;
}

// Data-sharing segments of a killed node are not removed by `fastdds shm clean`: remove the ones
// that appeared during this run and that no process maps any more.
void remove_orphaned_datasharing(const std::vector<std::string>& before) {
  for (const auto& name : datasharing_segments()) {
    if (std::find(before.begin(), before.end(), name) != before.end()) continue;
    if (!mapped_by_any_process(name)) std::filesystem::remove("/dev/shm/" + name);
  }
}

// Without a monitor (or when it died) there is no trajectory: summary.json then holds the
// plant's and the controller's end records as they came over DDS, and says what is missing.
void write_summary_without_monitor(const Scenario& s, const std::string& dir, const transport::LauncherLink& link,
                                   bool monitor_requested, const std::string& run_id) {
  const nlohmann::json& plant = link.plant_end();
  nlohmann::json missing = nlohmann::json::array();
  if (monitor_requested) missing.push_back("trajectory.csv, timing.csv (the monitor died)");
  if (!plant.is_object()) missing.push_back("plant end record");
  if (!link.controller_end().is_object()) missing.push_back("controller end record");
  write_json(dir + "/summary.json", nlohmann::json{{"command", "run"},
                                                   {"monitor", false},
                                                   {"mode", to_string(s.mode)},
                                                   {"run_id", run_id},
                                                   {"version", version()},
                                                   {"complete", !monitor_requested && plant.is_object() &&
                                                                    link.controller_end().is_object()},
                                                   {"missing", missing},
                                                   {"deterministic", s.mode == TimingMode::lockstep && plant.is_object() &&
                                                                         plant.value("deterministic", false)},
                                                   {"scenario", scenario_json(s)},
                                                   {"plant", plant},
                                                   {"controller", link.controller_end()}});
  if (plant.is_object()) {
    std::cout << "  (no monitor) samples " << plant.value("samples", 0LL) << "   steps/s "
              << plant.value("steps_per_second", 0.0) << "   deadline misses " << plant.value("deadline_misses", 0LL)
              << "   watchdog trips " << plant.value("watchdog_trips", 0LL) << "\n";
  }
}

void print_report(const Scenario& s, const std::string& dir) {
  std::ifstream in(dir + "/summary.json");
  if (!in) {
    std::cout << "  (no summary.json written)\n";
    return;
  }
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) return;
  Summary sum;
  sum.rms_error = j.value("rms_error", 0.0);
  sum.max_abs_q = j.value("max_abs_q", 0.0);
  sum.max_abs_current = j.value("max_abs_current", 0.0);
  if (j["overshoot_pct"].is_number()) sum.overshoot_pct = j["overshoot_pct"].get<double>();
  if (j["settling_time_2pct"].is_number()) sum.settling_time_2pct = j["settling_time_2pct"].get<double>();
  sum.diverged = j.value("diverged", false);
  if (j["t_diverge"].is_number()) sum.t_diverge = j["t_diverge"].get<double>();
  sum.samples = j.value("samples", std::int64_t{0});
  std::cout << human_summary(s, sum);
  const auto& t = j["timing"];
  const auto& lat = t["command_latency_us"];
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "  latency state->command (us): p50 %.1f  p90 %.1f  p99 %.1f  p99.9 %.1f  max %.1f\n"
                "  deadline misses %lld (%.3f %%)   rejected samples %lld   watchdog trips %lld\n"
                "  telemetry samples received %lld of %lld published\n",
                lat.value("p50", 0.0), lat.value("p90", 0.0), lat.value("p99", 0.0), lat.value("p99_9", 0.0),
                lat.value("max", 0.0), static_cast<long long>(t.value("deadline_misses", 0LL)),
                t.value("deadline_miss_pct", 0.0), static_cast<long long>(t.value("rejected_samples", 0LL)),
                static_cast<long long>(t.value("watchdog_trips", 0LL)),
                static_cast<long long>(t.value("samples_received", 0LL)),
                static_cast<long long>(t.value("samples_published", 0LL)));
  std::cout << buf;
}

}  // namespace

int cmd_run(const Args& args) {
  const ScenarioArgs a =
      parse_scenario_args(args, {"--kill", "--match-timeout", "--timeout"}, {"--no-monitor"});
  if (a.help) {
    std::cout << kRunHelp;
    return 0;
  }
  const Scenario s = load_scenario(a.config, a.overrides);
  std::vector<KillAt> kills;
  for (std::size_t i = 0; i + 1 < a.rest.size(); ++i) {
    if (a.rest[i] != "--kill") continue;
    const std::string spec = a.rest[i + 1];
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
    kills.push_back({name, time});
  }
  const bool monitor = !has_flag(a.rest, "--no-monitor");
  for (const auto& k : kills) {
    if (k.name == "monitor" && !monitor) throw UsageError("--kill monitor@...: there is no monitor with --no-monitor");
  }
  const double match_timeout = a.rest.empty() || !flag_value(a.rest, "--match-timeout")
                                   ? 15.0
                                   : parse_double("--match-timeout", *flag_value(a.rest, "--match-timeout"));
  if (!(match_timeout > 0.0)) throw UsageError("--match-timeout: expected seconds > 0");
  const double default_timeout =
      3 * match_timeout + 30.0 + (s.mode == TimingMode::realtime ? s.duration : static_cast<double>(s.samples()) / 500.0);
  const double timeout = flag_value(a.rest, "--timeout") ? parse_double("--timeout", *flag_value(a.rest, "--timeout"))
                                                         : default_timeout;
  if (!(timeout > 0.0)) throw UsageError("--timeout: expected seconds > 0");

  const std::string dir = a.out.value_or(s.output_dir + "/" + s.name + "-run");
  std::filesystem::create_directories(dir);
  // One run per directory: a second `doblab run` into it would clobber this one's files.
  const int dir_lock = ::open((dir + "/.doblab-run.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (dir_lock < 0 || ::flock(dir_lock, LOCK_EX | LOCK_NB) != 0) {
    throw UsageError("another doblab run is writing into " + dir + " (choose another --out)");
  }
  std::filesystem::remove(dir + "/summary.json");
  // The session: one run id for the three nodes; progress and end records come over DDS.
  const transport::SessionIdentity session = transport::SessionIdentity::of(s, runtime::new_run_id());
  const std::string run_id = runtime::run_id_text(session.run_id);
  transport::LauncherLink link(s, session);
  write_run_identity(dir, s, run_id, session.digest);

  std::vector<std::string> common{"--config", a.config, "--match-timeout", std::to_string(match_timeout),
                                  "--run-id", run_id, "--parent", std::to_string(::getpid())};
  for (const auto& o : a.overrides) {
    common.push_back("--set");
    common.push_back(o);
  }
  if (!monitor) common.push_back("--no-monitor");
  const std::string bins = bin_dir();
  const std::vector<std::string> segments_before = datasharing_segments();
  std::vector<Child> children;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // Ctrl-C reaches the nodes through the terminal's process group too; they stop cleanly.
  auto start = [&](const std::string& name, std::vector<std::string> extra, bool log_to_file) {
    std::vector<std::string> argv = common;
    argv.insert(argv.end(), extra.begin(), extra.end());
    Child c;
    c.name = name;
    const std::string log = log_to_file ? dir + "/" + name + ".log" : "";
    c.pid = spawn_process(bins + "/doblab-" + name, argv, log, log);
    c.running = true;
    children.push_back(c);
  };
  std::cout << "doblab run: " << s.name << " (" << to_string(s.mode) << ", T_s=" << s.sample_time << " s, "
            << s.samples() << " samples, domain " << s.network.domain << ") -> " << dir << "\n";
  if (monitor) start("monitor", {"--out", dir}, false);
  start("controller", {}, true);
  start("plant", {}, true);

  const auto t_start = std::chrono::steady_clock::now();
  std::optional<std::string> failure;
  auto stop_all = [&](int sig) {
    for (auto& c : children) {
      if (c.running) {
        c.killed_by_us = true;
        kill(c.pid, sig);
      }
    }
  };
  bool stopping = false;
  std::chrono::steady_clock::time_point stop_deadline;
  auto any_running = [&] {
    for (const auto& c : children) {
      if (c.running) return true;
    }
    return false;
  };
  bool killed_any = false;
  while (any_running()) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (auto& c : children) {
        if (c.pid != pid) continue;
        c.running = false;
        c.status = status;
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (!ok && !c.killed_by_us && !failure && !g_signal) {
          failure = "doblab-" + c.name + " died unexpectedly (" + describe(status) + ")";
        }
      }
      continue;
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (!stopping) {
      if (g_signal) {
        failure = std::string("interrupted (") + strsignal(g_signal) + "): stopping all nodes";
      } else if (elapsed > timeout) {
        failure = "run exceeded its time bound of " + std::to_string(timeout) + " s";
      }
      if (failure) {
        std::cerr << "doblab run: " << *failure << "\n";
        stop_all(SIGTERM);
        stopping = true;
        stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      }
    } else if (std::chrono::steady_clock::now() > stop_deadline) {
      stop_all(SIGKILL);
      killed_any = true;
      stop_deadline = std::chrono::steady_clock::now() + std::chrono::hours(1);
    }
    const double sim_time = static_cast<double>(link.poll()) * s.sample_time;
    for (auto& k : kills) {
      if (k.done || sim_time < k.time) continue;
      k.done = true;
      for (auto& c : children) {
        if (c.name == k.name && c.running) {
          c.killed_by_us = true;
          c.killed_by_fault = true;
          kill(c.pid, SIGKILL);
          killed_any = true;
          std::cout << "doblab run: fault injected: killed doblab-" << c.name << " (pid " << c.pid << ") at t=" << sim_time
                    << " s\n";
          std::ofstream(dir + "/launcher.jsonl", std::ios::app)
              << nlohmann::json{{"kind", "fault_injected"}, {"node", c.name}, {"t", sim_time}, {"signal", "SIGKILL"}}.dump()
              << "\n";
        }
      }
    }
    // Poll finely only while a --kill is pending (its timing precision); otherwise stay cheap.
    const bool kill_pending = std::any_of(kills.begin(), kills.end(), [](const KillAt& k) { return !k.done; });
    std::this_thread::sleep_for(std::chrono::microseconds(kill_pending ? 300 : 5000));
  }
  link.poll();
  if (killed_any) {
    clean_shared_memory();
    remove_orphaned_datasharing(segments_before);
  }

  std::cout << "doblab run: nodes finished:";
  for (const auto& c : children) {
    std::cout << " " << c.name << "=" << describe(c.status) << (c.killed_by_fault ? " (killed by --kill)" : "");
  }
  std::cout << "\n";
  const auto monitor_child = std::find_if(children.begin(), children.end(), [](const Child& c) { return c.name == "monitor"; });
  const bool monitor_ok = monitor_child != children.end() && WIFEXITED(monitor_child->status) &&
                          std::filesystem::exists(dir + "/summary.json");
  if (monitor && monitor_ok) {
    print_report(s, dir);
  } else {
    write_summary_without_monitor(s, dir, link, monitor, run_id);
    if (monitor) std::cout << "  the monitor died: summary.json says complete: false and what is missing\n";
  }
  std::cout << "  session " << run_id << "\n";
  // A node killed by --kill is a fault the user asked for, but the record of that run is
  // incomplete when it was the monitor: exit 1 so that scripts notice.
  if (!failure && monitor && !monitor_ok) failure = "doblab-monitor died: the record is incomplete";
  if (failure) {
    std::cerr << "doblab run: FAILED: " << *failure << "\n";
    for (const auto& c : children) {
      if (c.name != "monitor" && !(WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0)) {
        std::cerr << "--- " << c.name << ".log (tail) ---\n" << tail_of_file(dir + "/" + c.name + ".log", 1500) << "\n";
      }
    }
    return g_signal ? 130 : 1;
  }
  return 0;
}

}  // namespace doblab::cli
