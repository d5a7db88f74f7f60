// Command line shared by doblab-plant, doblab-controller and doblab-monitor:
//   --config FILE [--set key.path=value]... [--out DIR] [--match-timeout S]
//   [--run-id HEX] [--parent PID] [--no-monitor] [--http [ADDR:]PORT] [--resume] [--axes I[,J...]]
//   [--foxglove [ADDR:]PORT]
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/scenario/scenario.hpp"

namespace doblab::transport {

struct NodeOptions {
  std::string program;
  std::string config;
  std::vector<std::string> overrides;
  std::optional<std::string> out;
  double match_timeout = 15.0;     // s to wait for the peers to appear
  std::optional<long> parent_pid;  // launched by `doblab run`: die with that process
  std::optional<std::uint64_t> run_id;  // the session to own (plant) or join (controller, monitor)
  bool expect_monitor = true;      // plant/controller wait for the monitor to match
  std::optional<std::string> http;  // monitor: serve the live dashboard on [ADDR:]PORT
  std::optional<std::string> foxglove;  // monitor: serve the Foxglove WebSocket feed on [ADDR:]PORT
  std::optional<std::string> warm_start;  // controller: restore this checkpoint file (warm restart)
  bool standby = false;                   // controller: the hot standby (lower ownership strength)
  bool resume = false;              // monitor: reopen the run dir's record and append (a restart)
  bool profile = false;             // every thread's time over the loop in the end record (docs/performance.md)
  std::vector<std::uint32_t> axes;  // controller of a robot: the joints it serves (empty: all);
                                    // monitor of a robot: the one joint of its live page (default 0)
};

// Parses argv and loads the scenario; on bad input prints a clear message and exits 2.
NodeOptions parse_node_options(int argc, char** argv, const char* program, const char* description);
Scenario load_node_scenario(const NodeOptions& o);

}  // namespace doblab::transport
