#include "launch/fault_executor.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <thread>

#include "core/base/atomic_file.hpp"
#include "core/loop/controller_checkpoint.hpp"

namespace doblab::cli {

namespace {

nlohmann::json step_json(const ProcessStep& st) {
  return nlohmann::json{{"fault", st.fault}, {"action", to_string(st.action)}, {"node", st.node}};
}

}  // namespace

FaultExecutor::FaultExecutor(const Scenario& s, const LaunchRequest& r, ProcessSet& procs, transport::LauncherLink& link,
                             std::map<std::string, std::vector<std::string>> extras)
    : s_(s),
      r_(r),
      procs_(procs),
      link_(link),
      extras_(std::move(extras)),
      steps_(s.faults.process_steps()),
      kill_done_(r.kills.size(), false) {}

bool FaultExecutor::pending() const {
  return std::find(kill_done_.begin(), kill_done_.end(), false) != kill_done_.end() || next_step_ < steps_.size();
}

nlohmann::json FaultExecutor::execute(const ProcessStep& st) {
  nlohmann::json d = step_json(st);
  Child* c = procs_.running(st.node);
  if (!c) {
    d["error"] = "doblab-" + st.node + " is not running";
    return d;
  }
  d["pid"] = c->outcome.pid;
  // Lockstep: the controller publishes its unsent records before it is stopped or killed, the
  // monitor writes every row it holds a controller record for before it is killed.
  const bool hands_on = (st.node == "controller" && (st.action == ProcessAction::kill || st.action == ProcessAction::stop)) ||
                        (st.node == "monitor" && st.action == ProcessAction::kill);
  if (hands_on && s_.mode == TimingMode::lockstep) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!link_.ready(next_step_) && std::chrono::steady_clock::now() < end) {
      link_.poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    d["records_flushed"] = link_.ready(next_step_);
  }
  const nlohmann::json done = signal(*c, st);
  d.update(done);
  return d;
}

// SIGKILL, SIGSTOP or SIGCONT to the child, confirmed by waitpid.
nlohmann::json FaultExecutor::signal(Child& c, const ProcessStep& st) {
  const pid_t pid = c.outcome.pid;
  int status = 0;
  bool ok = false;
  switch (st.action) {
    case ProcessAction::kill:
      procs_.observe_shm();
      c.stopped_by_us = true;
      c.outcome.killed_by_fault = true;
      ::kill(pid, SIGKILL);
      ok = wait_status(pid, 0, status, [](int w) { return WIFSIGNALED(w) || WIFEXITED(w); });
      if (ok) {
        c.running = false;
        c.outcome.status = status;
        procs_.clean_shm_of(c.outcome.name, pid);  // now: a restart replaces the pid
      }
      break;
    case ProcessAction::stop:
      ::kill(pid, SIGSTOP);
      ok = wait_status(pid, WUNTRACED, status, [](int w) { return WIFSTOPPED(w); });
      break;
    case ProcessAction::resume:
      ::kill(pid, SIGCONT);
      ok = wait_status(pid, WCONTINUED, status, [](int w) { return WIFCONTINUED(w); });
      break;
    case ProcessAction::restart_cold:
    case ProcessAction::restart_warm:
      return nlohmann::json::object();  // restart() handles these
  }
  if (!ok) return nlohmann::json{{"error", "no confirmation from waitpid within 5 s"}};
  return nlohmann::json::object();
}

// The crashed controller's last checkpoint in the run directory, for --warm-start.
std::optional<std::string> FaultExecutor::write_checkpoint(const ProcessStep& st, std::vector<std::string>& extra,
                                                           nlohmann::json& d) {
  link_.poll();
  if (!link_.checkpoint()) return "no checkpoint of the controller was received (warm restart)";
  const std::string file = r_.dir + "/checkpoint-" + std::to_string(st.fault) + ".json";
  AtomicFile f(file);
  f.write(checkpoint_text(*link_.checkpoint()));
  f.commit();
  extra.insert(extra.end(), {"--warm-start", file});
  d["checkpoint_k"] = link_.checkpoint()->k;
  return std::nullopt;
}

nlohmann::json FaultExecutor::restart(const ProcessStep& st) {
  nlohmann::json d = step_json(st);
  if (procs_.running(st.node)) {
    d["error"] = "doblab-" + st.node + " is still running";
    return d;
  }
  const auto before = link_.members(st.node, /*all=*/true);
  std::vector<std::string> extra = extras_[st.node];
  if (st.node == "monitor") extra.push_back("--resume");
  if (st.action == ProcessAction::restart_warm) {
    if (const auto error = write_checkpoint(st, extra, d)) {
      d["error"] = *error;
      return d;
    }
  }
  procs_.start(st.node, extra, st.node == "monitor" ? "" : st.node + "-restart-" + std::to_string(st.fault) + ".log");
  d["pid"] = procs_.last().outcome.pid;
  return await_join(st, before, d);
}

// Done when the restarted node's participant joined the session (the plant then waits for its
// readers), bounded by the match timeout.
nlohmann::json FaultExecutor::await_join(const ProcessStep& st, const std::vector<transport::GuidPrefix>& before,
                                         nlohmann::json d) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(r_.match_timeout * 1000));
  Child& c = procs_.last();
  while (std::chrono::steady_clock::now() < end) {
    for (const auto& p : link_.members(st.node)) {
      if (std::find(before.begin(), before.end(), p) == before.end()) return d;
    }
    int status = 0;
    if (waitpid(c.outcome.pid, &status, WNOHANG) == c.outcome.pid) {
      c.running = false;
      c.outcome.status = status;
      d["error"] = "the restarted doblab-" + st.node + " exited (" + c.outcome.describe() + ")";
      return d;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  d["error"] = "the restarted doblab-" + st.node + " did not join the session within the match timeout";
  return d;
}

void FaultExecutor::report(const ProcessStep& st, const nlohmann::json& d) {
  nlohmann::json line = d;
  line["kind"] = "fault_injected";
  line["step"] = next_step_;
  std::ofstream(r_.dir + "/launcher.jsonl", std::ios::app) << line.dump() << "\n";
  static const char* const kDone[] = {"stopped", "continued", "killed", "restarted (cold)", "restarted (warm)"};
  std::cout << "doblab run: fault injected: " << kDone[static_cast<int>(st.action)] << " doblab-" << st.node
            << (d.contains("pid") ? " (pid " + d["pid"].dump() + ")" : "") << " at t=" << d["t"].get<double>()
            << " s (faults[" << st.fault << "])" << (d.contains("error") ? " FAILED: " + d["error"].get<std::string>() : "")
            << std::endl;
}

void FaultExecutor::run_due_steps(std::int64_t progress_k, std::optional<std::string>& failure) {
  while (next_step_ < steps_.size() && !failure) {
    const ProcessStep& st = steps_[next_step_];
    if (!r_.starts(st.node)) {  // another host's launcher executes it
      ++next_step_;
      continue;
    }
    const bool due = s_.mode == TimingMode::lockstep ? link_.held(next_step_) : progress_k >= st.k;
    if (!due) return;
    const bool is_restart = st.action == ProcessAction::restart_cold || st.action == ProcessAction::restart_warm;
    nlohmann::json d = is_restart ? restart(st) : execute(st);
    d["k"] = st.k;
    d["t"] = static_cast<double>(st.k) * s_.sample_time;
    if (d.contains("error")) {
      failure = "fault " + std::to_string(st.fault) + " (" + to_string(st.action) + " " + st.node +
                "): " + d["error"].get<std::string>();
    } else {
      link_.done(next_step_, st.k, d);
    }
    report(st, d);
    ++next_step_;
  }
}

void FaultExecutor::run_due_kills(std::int64_t progress_k) {
  const double sim_time = static_cast<double>(progress_k) * s_.sample_time;
  for (std::size_t i = 0; i < r_.kills.size(); ++i) {
    if (kill_done_[i] || sim_time < r_.kills[i].time) continue;
    kill_done_[i] = true;
    procs_.observe_shm();
    for (Child& child : procs_.children()) {
      if (child.outcome.name != r_.kills[i].node || !child.running) continue;
      child.stopped_by_us = true;
      child.outcome.killed_by_fault = true;
      ::kill(child.outcome.pid, SIGKILL);  // reaped by the launcher's loop
      std::cout << "doblab run: fault injected: killed doblab-" << child.outcome.name << " (pid " << child.outcome.pid
                << ") at t=" << sim_time << " s\n";
      std::ofstream(r_.dir + "/launcher.jsonl", std::ios::app)
          << nlohmann::json{{"kind", "fault_injected"}, {"node", child.outcome.name}, {"t", sim_time}, {"signal", "SIGKILL"}}
                 .dump()
          << "\n";
    }
  }
}

}  // namespace doblab::cli
