// The launcher as a library (docs/design.md §1): starts a run's nodes on this host
// (launch/process_set.hpp), executes the timeline's process faults and the --kill shortcuts at
// their simulated times (launch/fault_executor.hpp, progress from the session over DDS), stops
// everything on a signal, a time bound or a node's unexpected death, removes its nodes'
// shared-memory files, and returns what happened as data — never by scraping a node's log.
// `doblab run` prints it; tests and sweeps can call it directly.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/scenario/scenario.hpp"
#include "launch/process_set.hpp"

namespace doblab::cli {

struct KillAt {
  std::string node;  // plant | controller | monitor
  double time = 0.0;  // s of simulated (lockstep) or run (realtime) time
  std::string spec;   // as written after --kill, for messages
};

struct LaunchRequest {
  std::string config;                  // scenario file, passed to the nodes
  std::vector<std::string> overrides;  // --set, passed on
  std::string dir;                     // run directory
  std::vector<std::string> nodes{"plant", "controller", "monitor"};  // the ones started here
  bool expect_monitor = true;          // false: --no-monitor (nobody records)
  std::vector<KillAt> kills;
  std::vector<std::string> monitor_args;  // more arguments for doblab-monitor (--http ADDR:PORT)
  std::optional<std::uint64_t> run_id;  // join this session (else new, or the live one)
  double match_timeout = 15.0;
  double timeout = 60.0;  // bound on the whole run, s
  bool profile = false;   // --profile: the nodes' end records say where their threads spent the loop
  bool force = false;     // a `dir` holding a finished run is cleared first (else refused)
  std::optional<int> dashboard_port;  // the monitor serves the page on 127.0.0.1:PORT (--http)
  std::optional<std::size_t> dashboard_axis;  // a robot's joint on that page (--axes I to the monitor)
  bool starts(const std::string& node) const {  // is `node` one of the nodes started here?
    for (const auto& n : nodes) {
      if (n == node) return true;
    }
    return false;
  }
};

struct LaunchResult {
  std::string run_id;
  std::vector<NodeOutcome> nodes;
  std::optional<std::string> failure;  // why the run failed (a node died, time bound, signal)
  bool interrupted = false;            // SIGINT/SIGTERM
  nlohmann::json plant_end;            // the nodes' end records as they came over DDS
  nlohmann::json controller_end;
  std::map<std::uint32_t, nlohmann::json> plant_ends, controller_ends;  // by joint (a robot's)
  const NodeOutcome* node(const std::string& name) const;
};

// Throws UsageError for a run directory that another launcher holds.
LaunchResult launch(const Scenario& s, const LaunchRequest& r);

}  // namespace doblab::cli
