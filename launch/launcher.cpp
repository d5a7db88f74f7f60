#include "launch/launcher.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <thread>

#include "core/base/usage_error.hpp"
#include "launch/fault_executor.hpp"
#include "launch/process_set.hpp"
#include "core/base/number_text.hpp"
#include "core/base/run_dir_lock.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/scenario/session.hpp"
#include "session/launcher_link.hpp"

namespace doblab::cli {

namespace {

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

// The session: one run id for this run's nodes (new when the plant starts here, else the one
// given or the one live session on the domain).
std::uint64_t run_id_of(const Scenario& s, const LaunchRequest& r) {
  if (r.run_id) return *r.run_id;
  if (r.starts("plant")) return runtime::new_run_id();
  return transport::find_run_id(s, std::chrono::milliseconds(static_cast<long>(r.match_timeout * 1000)), "doblab run");
}

// What every node is given.
std::vector<std::string> common_args(const LaunchRequest& r, const std::string& run_id) {
  std::vector<std::string> common{"--config", r.config, "--match-timeout", write_number_text(r.match_timeout, 17),
                                  "--run-id", run_id, "--parent", std::to_string(::getpid())};
  for (const auto& o : r.overrides) {
    common.push_back("--set");
    common.push_back(o);
  }
  if (!r.expect_monitor) common.push_back("--no-monitor");
  if (r.profile) common.push_back("--profile");
  return common;
}

// The controllers: one, or a robot's one per joint (robot.controller_processes: per_axis):
// "controller" serves joint 0 (--axes 0), "controller.i" joint i, each with its own log.
void start_controllers(ProcessSet& procs, const Scenario& s) {
  if (!s.robot || s.robot->controller_count(s.axes.size()) == 1) {
    procs.start("controller", {}, "controller.log");
    return;
  }
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    const std::string name = i == 0 ? "controller" : "controller." + std::to_string(i);
    procs.start(name, {"--axes", std::to_string(i)}, name + ".log");
  }
}

// Starts the nodes asked for, the monitor first and the plant last; returns each one's own
// arguments (given again on a restart).
std::map<std::string, std::vector<std::string>> start_nodes(ProcessSet& procs, const Scenario& s, const LaunchRequest& r) {
  std::map<std::string, std::vector<std::string>> extras;
  if (r.starts("monitor")) {
    extras["monitor"] = {"--out", r.dir};
    extras["monitor"].insert(extras["monitor"].end(), r.monitor_args.begin(), r.monitor_args.end());
    procs.start("monitor", extras["monitor"], "");
  }
  if (r.starts("controller")) start_controllers(procs, s);
  if (r.starts("controller") && s.controller.standby) procs.start("standby", {"--standby"}, "standby.log");
  if (r.starts("plant")) procs.start("plant", {}, "plant.log");
  return extras;
}

// Why the run must stop now (a signal, the time bound), or nullopt.
std::optional<std::string> stop_reason(double elapsed, const LaunchRequest& r, LaunchResult& result) {
  if (g_signal) {
    result.interrupted = true;
    return std::string("interrupted (") + strsignal(g_signal) + "): stopping all nodes";
  }
  if (elapsed > r.timeout) return "run exceeded its time bound of " + std::to_string(r.timeout) + " s";
  return std::nullopt;
}

// How a node's end is told: exit 2 and 3 are the nodes' own verdicts (README's exit codes).
std::string failure_of(const NodeOutcome& o) {
  if (WIFEXITED(o.status) && WEXITSTATUS(o.status) == 3) {
    return " did not find its peers (exit code 3): what it saw on the domain is in its log below";
  }
  if (WIFEXITED(o.status) && WEXITSTATUS(o.status) == 2) return " refused its input (exit code 2): see its log below";
  return " died unexpectedly (" + o.describe() + ")";
}

// Until every node has ended: reap them, stop all on a failure (SIGTERM, SIGKILL 5 s later),
// follow the plant's progress and execute the faults due.
void supervise(ProcessSet& procs, FaultExecutor& faults, transport::LauncherLink& link, const LaunchRequest& r,
               LaunchResult& result) {
  const auto t_start = std::chrono::steady_clock::now();
  bool stopping = false;
  std::chrono::steady_clock::time_point stop_deadline;
  while (procs.any_running()) {
    if (const Child* c = procs.reap()) {
      if (!c->outcome.exited_ok() && !c->stopped_by_us && !result.failure && !g_signal) {
        result.failure = "doblab-" + c->outcome.name + failure_of(c->outcome);
      }
      continue;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!stopping) {
      if (!result.failure) result.failure = stop_reason(std::chrono::duration<double>(now - t_start).count(), r, result);
      if (result.failure) {
        std::cerr << "doblab run: " << *result.failure << "\n";
        procs.signal_all(SIGTERM);
        stopping = true;
        stop_deadline = now + std::chrono::seconds(5);
      }
    } else if (now > stop_deadline) {
      procs.observe_shm();
      procs.signal_all(SIGKILL);
      stop_deadline = now + std::chrono::hours(1);
    }
    procs.observe_shm_if_due();
    const std::int64_t progress_k = link.poll();
    faults.run_due_steps(progress_k, result.failure);
    faults.run_due_kills(progress_k);
    // Poll finely only while a fault is pending (its timing precision); otherwise stay cheap.
    std::this_thread::sleep_for(std::chrono::microseconds(faults.pending() ? 300 : 5000));
  }
}

}  // namespace

const NodeOutcome* LaunchResult::node(const std::string& name) const {
  for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) {  // the last one started (restarts)
    if (it->name == name) return &*it;
  }
  return nullptr;
}

namespace {
// The page's URL, printed once the monitor accepts connections on its port (bounded: 5 s), so
// that the URL never points at a port nobody (or someone else) serves yet.
void announce_dashboard(const LaunchRequest& r) {
  if (!r.dashboard_port) return;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < until && !g_signal) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<std::uint16_t>(*r.dashboard_port));
    const bool up = fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    if (fd >= 0) ::close(fd);
    if (up) {
      std::cout << "doblab run: dashboard at http://127.0.0.1:" << *r.dashboard_port << "/ (served by the monitor)" << std::endl;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::cout << "doblab run: the monitor's dashboard did not come up on 127.0.0.1:" << *r.dashboard_port
            << " within 5 s (see the monitor's messages)" << std::endl;
}
}  // namespace

LaunchResult launch(const Scenario& s, const LaunchRequest& r) {
  std::filesystem::create_directories(r.dir);
  if (const auto busy = lock_run_dir(r.dir)) throw UsageError(*busy);  // its nodes write under it
  if (r.force) {
    clear_run_files(r.dir);
  } else if (const auto held = finished_run_in(r.dir)) {
    throw UsageError(*held);
  }
  std::filesystem::remove(r.dir + "/summary.json");
  // Progress and end records come over DDS, in the session.
  const std::uint64_t id = run_id_of(s, r);
  const transport::SessionIdentity session = transport::SessionIdentity::of(s, id);
  LaunchResult result;
  result.run_id = runtime::run_id_text(id);
  transport::LauncherLink link(s, session);
  write_run_identity(r.dir, s, result.run_id, session.digest);

  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // Ctrl-C reaches the nodes through the terminal's process group too; they stop cleanly.
  ProcessSet procs(common_args(r, result.run_id), r.dir);
  FaultExecutor faults(s, r, procs, link, start_nodes(procs, s, r));
  announce_dashboard(r);
  supervise(procs, faults, link, r, result);
  link.poll();
  procs.clean_all_shm();
  result.nodes = procs.outcomes();
  result.plant_end = link.plant_end();
  result.controller_end = link.controller_end();
  result.plant_ends = link.plant_ends();
  result.controller_ends = link.controller_ends();
  return result;
}

}  // namespace doblab::cli
