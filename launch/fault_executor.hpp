// The launcher's fault executor (docs/design.md §8, docs/faults.md): the process faults of the
// scenario's timeline for the nodes started on this host — in lockstep when the plant holds for
// them (session/launcher_link.hpp), in realtime when its progress reaches them — and the --kill
// shortcuts at their simulated time. Each executed step is confirmed to the plant, written to
// launcher.jsonl ({kind, node, t} as the dashboard places it, plus what was done) and said on
// stdout; the first step that fails is the run's failure.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/scenario/scenario.hpp"
#include "launch/launcher.hpp"
#include "launch/process_set.hpp"
#include "session/launcher_link.hpp"

namespace doblab::cli {

class FaultExecutor {
 public:
  // `extras`: each node's own arguments, given again when it restarts.
  FaultExecutor(const Scenario& s, const LaunchRequest& r, ProcessSet& procs, transport::LauncherLink& link,
                std::map<std::string, std::vector<std::string>> extras);

  // The timeline's steps due at the plant's progress k; a failure is kept in `failure`.
  void run_due_steps(std::int64_t progress_k, std::optional<std::string>& failure);
  void run_due_kills(std::int64_t progress_k);  // the --kill shortcuts
  bool pending() const;                          // a step or a --kill is still to come

 private:
  nlohmann::json execute(const ProcessStep& st);  // kill, stop, resume
  nlohmann::json signal(Child& c, const ProcessStep& st);
  nlohmann::json restart(const ProcessStep& st);  // cold or warm
  std::optional<std::string> write_checkpoint(const ProcessStep& st, std::vector<std::string>& extra, nlohmann::json& d);
  nlohmann::json await_join(const ProcessStep& st, const std::vector<transport::GuidPrefix>& before, nlohmann::json d);
  void report(const ProcessStep& st, const nlohmann::json& d);

  const Scenario& s_;
  const LaunchRequest& r_;
  ProcessSet& procs_;
  transport::LauncherLink& link_;
  std::map<std::string, std::vector<std::string>> extras_;
  std::vector<ProcessStep> steps_;
  std::size_t next_step_ = 0;
  std::vector<bool> kill_done_;
};

}  // namespace doblab::cli
