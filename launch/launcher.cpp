#include "launch/launcher.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#include "core/base/usage_error.hpp"
#include "launch/process.hpp"
#include "launch/shm_cleanup.hpp"
#include "core/base/atomic_file.hpp"
#include "core/loop/controller_checkpoint.hpp"
#include "core/base/number_text.hpp"
#include "core/base/run_dir_lock.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/scenario/session.hpp"
#include "session/launcher_link.hpp"

namespace doblab::cli {

namespace {

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

struct Child {
  NodeOutcome outcome;
  bool running = false;
  bool stopped_by_us = false;  // --kill fault or shutdown
};

bool has(const std::vector<std::string>& v, const char* x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// waitpid until `done(status)` or ~5 s; false if it never came.
template <class Done>
bool wait_status(pid_t pid, int options, int& status, Done done) {
  for (int i = 0; i < 2500; ++i) {
    const pid_t r = waitpid(pid, &status, options | WNOHANG);
    if (r == pid && done(status)) return true;
    if (r < 0) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

}  // namespace

bool NodeOutcome::exited_ok() const { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

std::string NodeOutcome::describe() const {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "signal " + std::to_string(sig) + " (" + (strsignal(sig) ? strsignal(sig) : "?") + ")";
  }
  return "status " + std::to_string(status);
}

const NodeOutcome* LaunchResult::node(const std::string& name) const {
  for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) {  // the last one started (restarts)
    if (it->name == name) return &*it;
  }
  return nullptr;
}

LaunchResult launch(const Scenario& s, const LaunchRequest& r) {
  std::filesystem::create_directories(r.dir);
  if (const auto busy = lock_run_dir(r.dir)) throw UsageError(*busy);  // its nodes write under it
  std::filesystem::remove(r.dir + "/summary.json");
  // The session: one run id for this run's nodes (new when the plant starts here, else the one
  // given or the one live session on the domain); progress and end records come over DDS.
  const std::chrono::milliseconds match(static_cast<long>(r.match_timeout * 1000));
  const std::uint64_t id = r.run_id             ? *r.run_id
                           : has(r.nodes, "plant") ? runtime::new_run_id()
                                                   : transport::find_run_id(s, match, "doblab run");
  const transport::SessionIdentity session = transport::SessionIdentity::of(s, id);
  LaunchResult result;
  result.run_id = runtime::run_id_text(id);
  transport::LauncherLink link(s, session);
  write_run_identity(r.dir, s, result.run_id, session.digest);

  std::vector<std::string> common{"--config", r.config, "--match-timeout", write_number_text(r.match_timeout, 17),
                                  "--run-id", result.run_id, "--parent", std::to_string(::getpid())};
  for (const auto& o : r.overrides) {
    common.push_back("--set");
    common.push_back(o);
  }
  if (!r.expect_monitor) common.push_back("--no-monitor");
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // Ctrl-C reaches the nodes through the terminal's process group too; they stop cleanly.
  std::vector<Child> children;
  std::map<std::string, std::vector<std::string>> extras;  // per node, for restarts
  auto start = [&](const std::string& name, std::vector<std::string> extra, const std::string& log_name) {
    std::vector<std::string> argv = common;
    argv.insert(argv.end(), extra.begin(), extra.end());
    Child c;
    c.outcome.name = name;
    const std::string log = log_name.empty() ? "" : r.dir + "/" + log_name;
    const std::string program = name == "standby" ? "controller" : name;  // the standby is a controller
    // The nodes are the launcher's siblings, installed or in the build tree.
    c.outcome.pid = spawn_process(sibling_executable("doblab-" + program), argv, log, log);
    c.running = true;
    children.push_back(c);
  };
  if (has(r.nodes, "monitor")) {
    extras["monitor"] = {"--out", r.dir};
    extras["monitor"].insert(extras["monitor"].end(), r.monitor_args.begin(), r.monitor_args.end());
    start("monitor", extras["monitor"], "");
  }
  if (has(r.nodes, "controller")) start("controller", {}, "controller.log");
  if (has(r.nodes, "controller") && s.controller.standby) start("standby", {"--standby"}, "standby.log");
  if (has(r.nodes, "plant")) start("plant", {}, "plant.log");

  // Our nodes' Fast DDS shared-memory files, recorded while they live, removed after they end
  // (a killed node leaves them): nobody else's (shm_cleanup.hpp).
  ShmOwnership shm;
  auto t_observed = std::chrono::steady_clock::now() - std::chrono::hours(1);
  auto observe_shm = [&] {
    std::vector<pid_t> pids;
    for (const auto& c : children) {
      if (c.running) pids.push_back(c.outcome.pid);
    }
    shm.observe(pids);
    t_observed = std::chrono::steady_clock::now();
  };
  auto clean_shm_of = [&](const std::string& name, pid_t pid) {
    const std::vector<std::string> removed = shm.clean(pid);
    if (removed.empty()) return;
    std::cout << "doblab run: removed " << removed.size() << " shared-memory files left by doblab-" << name
              << " (pid " << pid << "):";
    for (const auto& f : removed) std::cout << " " << f;
    std::cout << "\n";
  };
  // The process faults of the timeline (docs/design.md §8): executed here for the nodes started
  // here, in lockstep when the plant holds for them, in realtime when its progress reaches them.
  const std::vector<ProcessStep> steps = s.faults.process_steps();
  std::size_t next_step = 0;
  auto running = [&](const std::string& name) -> Child* {
    for (auto it = children.rbegin(); it != children.rend(); ++it) {
      if (it->outcome.name == name && it->running) return &*it;
    }
    return nullptr;
  };
  auto execute = [&](const ProcessStep& st) -> nlohmann::json {
    nlohmann::json d{{"fault", st.fault}, {"action", to_string(st.action)}, {"node", st.node}};
    Child* c = running(st.node);
    if (!c) {
      d["error"] = "doblab-" + st.node + " is not running";
      return d;
    }
    const pid_t pid = c->outcome.pid;
    d["pid"] = pid;
    // Lockstep: the controller publishes its unsent records before it is stopped or killed.
    if (st.node == "controller" && s.mode == TimingMode::lockstep &&
        (st.action == ProcessAction::kill || st.action == ProcessAction::stop)) {
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (!link.ready(next_step) && std::chrono::steady_clock::now() < end) {
        link.poll();
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      d["records_flushed"] = link.ready(next_step);
    }
    int status = 0;
    bool ok = false;
    switch (st.action) {
      case ProcessAction::kill:
        observe_shm();
        c->stopped_by_us = true;
        c->outcome.killed_by_fault = true;
        ::kill(pid, SIGKILL);
        ok = wait_status(pid, 0, status, [](int st) { return WIFSIGNALED(st) || WIFEXITED(st); });
        if (ok) {
          c->running = false;
          c->outcome.status = status;
          clean_shm_of(c->outcome.name, pid);  // now: a restart replaces c->outcome.pid
        }
        break;
      case ProcessAction::stop:
        ::kill(pid, SIGSTOP);
        ok = wait_status(pid, WUNTRACED, status, [](int st) { return WIFSTOPPED(st); });
        break;
      case ProcessAction::resume:
        ::kill(pid, SIGCONT);
        ok = wait_status(pid, WCONTINUED, status, [](int st) { return WIFCONTINUED(st); });
        break;
      case ProcessAction::restart_cold:
      case ProcessAction::restart_warm:
        break;  // restart() handles these
    }
    if (!ok) d["error"] = "no confirmation from waitpid within 5 s";
    return d;
  };
  auto restart = [&](const ProcessStep& st) -> nlohmann::json {
    nlohmann::json d{{"fault", st.fault}, {"action", to_string(st.action)}, {"node", st.node}};
    if (running(st.node)) {
      d["error"] = "doblab-" + st.node + " is still running";
      return d;
    }
    const auto before = link.members(st.node, /*all=*/true);
    std::vector<std::string> extra = extras[st.node];
    if (st.node == "monitor") extra.push_back("--resume");
    if (st.action == ProcessAction::restart_warm) {  // the crashed controller's last checkpoint
      link.poll();
      if (!link.checkpoint()) {
        d["error"] = "no checkpoint of the controller was received (warm restart)";
        return d;
      }
      const std::string file = r.dir + "/checkpoint-" + std::to_string(st.fault) + ".json";
      AtomicFile f(file);
      f.write(checkpoint_text(*link.checkpoint()));
      f.commit();
      extra.insert(extra.end(), {"--warm-start", file});
      d["checkpoint_k"] = link.checkpoint()->k;
    }
    start(st.node, extra, st.node == "monitor" ? "" : st.node + "-restart-" + std::to_string(st.fault) + ".log");
    d["pid"] = children.back().outcome.pid;
    // Done when its participant joined the session (the plant then waits for its readers).
    const auto end = std::chrono::steady_clock::now() + match;
    while (std::chrono::steady_clock::now() < end) {
      for (const auto& p : link.members(st.node)) {
        if (std::find(before.begin(), before.end(), p) == before.end()) return d;
      }
      int status = 0;
      if (waitpid(children.back().outcome.pid, &status, WNOHANG) == children.back().outcome.pid) {
        children.back().running = false;
        children.back().outcome.status = status;
        d["error"] = "the restarted doblab-" + st.node + " exited (" + children.back().outcome.describe() + ")";
        return d;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    d["error"] = "the restarted doblab-" + st.node + " did not join the session within the match timeout";
    return d;
  };
  auto run_due_steps = [&](std::int64_t progress_k) {
    while (next_step < steps.size() && !result.failure) {
      const ProcessStep& st = steps[next_step];
      if (!has(r.nodes, st.node.c_str())) {  // another host's launcher executes it
        ++next_step;
        continue;
      }
      const bool due = s.mode == TimingMode::lockstep ? link.held(next_step) : progress_k >= st.k;
      if (!due) return;
      const bool is_restart = st.action == ProcessAction::restart_cold || st.action == ProcessAction::restart_warm;
      nlohmann::json d = is_restart ? restart(st) : execute(st);
      d["k"] = st.k;
      d["t"] = static_cast<double>(st.k) * s.sample_time;
      if (d.contains("error")) {
        result.failure = "fault " + std::to_string(st.fault) + " (" + to_string(st.action) + " " + st.node +
                         "): " + d["error"].get<std::string>();
      } else {
        link.done(next_step, st.k, d);
      }
      // launcher.jsonl: {kind, node, t} as the dashboard places it, plus what was done.
      nlohmann::json line = d;
      line["kind"] = "fault_injected";
      line["step"] = next_step;
      std::ofstream(r.dir + "/launcher.jsonl", std::ios::app) << line.dump() << "\n";
      static const char* const kDone[] = {"stopped", "continued", "killed", "restarted (cold)", "restarted (warm)"};
      std::cout << "doblab run: fault injected: " << kDone[static_cast<int>(st.action)] << " doblab-" << st.node
                << (d.contains("pid") ? " (pid " + d["pid"].dump() + ")" : "") << " at t=" << d["t"].get<double>()
                << " s (faults[" << st.fault << "])"
                << (d.contains("error") ? " FAILED: " + d["error"].get<std::string>() : "") << std::endl;
      ++next_step;
    }
  };

  std::vector<bool> kill_done(r.kills.size(), false);
  const auto t_start = std::chrono::steady_clock::now();
  auto stop_all = [&](int sig) {
    for (auto& c : children) {
      if (c.running) {
        c.stopped_by_us = true;
        kill(c.outcome.pid, sig);
      }
    }
  };
  auto any_running = [&] { return std::any_of(children.begin(), children.end(), [](const Child& c) { return c.running; }); };
  bool stopping = false;
  std::chrono::steady_clock::time_point stop_deadline;
  while (any_running()) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (auto& c : children) {
        if (c.outcome.pid != pid) continue;
        c.running = false;
        c.outcome.status = status;
        if (!c.outcome.exited_ok() && !c.stopped_by_us && !result.failure && !g_signal) {
          result.failure = "doblab-" + c.outcome.name + " died unexpectedly (" + c.outcome.describe() + ")";
        }
      }
      continue;
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (!stopping) {
      if (g_signal) {
        result.interrupted = true;
        result.failure = std::string("interrupted (") + strsignal(g_signal) + "): stopping all nodes";
      } else if (elapsed > r.timeout) {
        result.failure = "run exceeded its time bound of " + std::to_string(r.timeout) + " s";
      }
      if (result.failure) {
        std::cerr << "doblab run: " << *result.failure << "\n";
        stop_all(SIGTERM);
        stopping = true;
        stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      }
    } else if (std::chrono::steady_clock::now() > stop_deadline) {
      observe_shm();
      stop_all(SIGKILL);
      stop_deadline = std::chrono::steady_clock::now() + std::chrono::hours(1);
    }
    if (std::chrono::steady_clock::now() - t_observed > std::chrono::milliseconds(100)) observe_shm();
    const std::int64_t progress_k = link.poll();
    run_due_steps(progress_k);
    const double sim_time = static_cast<double>(progress_k) * s.sample_time;
    for (std::size_t i = 0; i < r.kills.size(); ++i) {
      if (kill_done[i] || sim_time < r.kills[i].time) continue;
      kill_done[i] = true;
      observe_shm();
      for (auto& c : children) {
        if (c.outcome.name != r.kills[i].node || !c.running) continue;
        c.stopped_by_us = true;
        c.outcome.killed_by_fault = true;
        kill(c.outcome.pid, SIGKILL);
        std::cout << "doblab run: fault injected: killed doblab-" << c.outcome.name << " (pid " << c.outcome.pid
                  << ") at t=" << sim_time << " s\n";
        std::ofstream(r.dir + "/launcher.jsonl", std::ios::app)
            << nlohmann::json{{"kind", "fault_injected"}, {"node", c.outcome.name}, {"t", sim_time}, {"signal", "SIGKILL"}}
                   .dump()
            << "\n";
      }
    }
    // Poll finely only while a --kill is pending (its timing precision); otherwise stay cheap.
    const bool pending = std::find(kill_done.begin(), kill_done.end(), false) != kill_done.end() ||
                         next_step < steps.size();
    std::this_thread::sleep_for(std::chrono::microseconds(pending ? 300 : 5000));
  }
  link.poll();
  for (const auto& c : children) clean_shm_of(c.outcome.name, c.outcome.pid);
  for (const auto& c : children) result.nodes.push_back(c.outcome);
  result.plant_end = link.plant_end();
  result.controller_end = link.controller_end();
  return result;
}

}  // namespace doblab::cli
