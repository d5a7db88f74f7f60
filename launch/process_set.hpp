// The launcher's processes (docs/architecture.md, "launch"): the nodes it started on this host,
// each spawned with an argv (launch/process.hpp, never a shell), waited for and signalled by
// PID only; and the Fast DDS shared-memory files they own, recorded while they live and removed
// after they end (launch/shm_cleanup.hpp: a killed node leaves them; nobody else's are touched).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "launch/shm_cleanup.hpp"

namespace doblab::cli {

struct NodeOutcome {
  std::string name;
  pid_t pid = -1;
  int status = 0;                // waitpid status
  bool killed_by_fault = false;  // a --kill
  bool exited_ok() const;
  std::string describe() const;  // "exit code 0", "signal 9 (Killed)"
};

struct Child {
  NodeOutcome outcome;
  bool running = false;
  bool stopped_by_us = false;  // a fault or the shutdown
};

// waitpid(pid, options | WNOHANG) until `done(status)` or about 5 s; false if it never came.
bool wait_status(pid_t pid, int options, int& status, const std::function<bool(int)>& done);

class ProcessSet {
 public:
  // `common`: the arguments every node gets; `dir`: the run directory (the nodes' logs).
  ProcessSet(std::vector<std::string> common, std::string dir);

  // doblab-<name> (the standby and "controller.i" are controllers) with common + extra, its output to
  // dir/log_name ("" = inherited).
  void start(const std::string& name, const std::vector<std::string>& extra, const std::string& log_name);
  Child* running(const std::string& name);  // the latest running child of that name
  Child& last() { return children_.back(); }
  std::vector<Child>& children() { return children_; }
  bool any_running() const;
  void signal_all(int sig);  // every running child, marked as stopped by us
  // One exited child reaped and marked (nullptr when none has exited).
  Child* reap();

  void observe_shm();         // the shared-memory files of the running children, now
  void observe_shm_if_due();  // … when 100 ms have passed since the last look
  void clean_shm_of(const std::string& name, pid_t pid);  // said on stdout
  void clean_all_shm();
  std::vector<NodeOutcome> outcomes() const;

 private:
  std::vector<std::string> common_;
  std::string dir_;
  std::vector<Child> children_;
  ShmOwnership shm_;
  std::chrono::steady_clock::time_point observed_ = std::chrono::steady_clock::now() - std::chrono::hours(1);
};

}  // namespace doblab::cli
