#include "launch/process_set.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstring>
#include <iostream>
#include <thread>

#include "launch/process.hpp"

namespace doblab::cli {

bool NodeOutcome::exited_ok() const { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

std::string NodeOutcome::describe() const {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "signal " + std::to_string(sig) + " (" + (strsignal(sig) ? strsignal(sig) : "?") + ")";
  }
  return "status " + std::to_string(status);
}

bool wait_status(pid_t pid, int options, int& status, const std::function<bool(int)>& done) {
  for (int i = 0; i < 2500; ++i) {
    const pid_t r = waitpid(pid, &status, options | WNOHANG);
    if (r == pid && done(status)) return true;
    if (r < 0) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

ProcessSet::ProcessSet(std::vector<std::string> common, std::string dir) : common_(std::move(common)), dir_(std::move(dir)) {}

void ProcessSet::start(const std::string& name, const std::vector<std::string>& extra, const std::string& log_name) {
  std::vector<std::string> argv = common_;
  argv.insert(argv.end(), extra.begin(), extra.end());
  Child c;
  c.outcome.name = name;
  const std::string log = log_name.empty() ? "" : dir_ + "/" + log_name;
  // The standby and a robot's controller of joint i ("controller.i") are controllers.
  const std::string program = name == "standby" || name.rfind("controller.", 0) == 0 ? "controller" : name;
  // The nodes are the launcher's siblings, installed or in the build tree.
  c.outcome.pid = spawn_process(sibling_executable("doblab-" + program), argv, log, log);
  c.running = true;
  children_.push_back(c);
}

Child* ProcessSet::running(const std::string& name) {
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    if (it->outcome.name == name && it->running) return &*it;
  }
  return nullptr;
}

bool ProcessSet::any_running() const {
  return std::any_of(children_.begin(), children_.end(), [](const Child& c) { return c.running; });
}

void ProcessSet::signal_all(int sig) {
  for (auto& c : children_) {
    if (c.running) {
      c.stopped_by_us = true;
      ::kill(c.outcome.pid, sig);
    }
  }
}

Child* ProcessSet::reap() {
  int status = 0;
  const pid_t pid = waitpid(-1, &status, WNOHANG);
  if (pid <= 0) return nullptr;
  Child* found = nullptr;
  for (auto& c : children_) {
    if (c.outcome.pid != pid) continue;
    c.running = false;
    c.outcome.status = status;
    found = &c;
  }
  return found;
}

void ProcessSet::observe_shm() {
  std::vector<pid_t> pids;
  for (const auto& c : children_) {
    if (c.running) pids.push_back(c.outcome.pid);
  }
  shm_.observe(pids);
  observed_ = std::chrono::steady_clock::now();
}

void ProcessSet::observe_shm_if_due() {
  if (std::chrono::steady_clock::now() - observed_ > std::chrono::milliseconds(100)) observe_shm();
}

void ProcessSet::clean_shm_of(const std::string& name, pid_t pid) {
  const std::vector<std::string> removed = shm_.clean(pid);
  if (removed.empty()) return;
  std::cout << "doblab run: removed " << removed.size() << " shared-memory files left by doblab-" << name << " (pid "
            << pid << "):";
  for (const auto& f : removed) std::cout << " " << f;
  std::cout << "\n";
}

void ProcessSet::clean_all_shm() {
  for (const auto& c : children_) clean_shm_of(c.outcome.name, c.outcome.pid);
}

std::vector<NodeOutcome> ProcessSet::outcomes() const {
  std::vector<NodeOutcome> out;
  for (const auto& c : children_) out.push_back(c.outcome);
  return out;
}

}  // namespace doblab::cli
