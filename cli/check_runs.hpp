// How `doblab check` runs one scenario, in its expectation mode and with --chaos alike:
// `doblab simulate` in this process (its report captured into a log file) and `doblab run` as a
// child process (an argv, never a shell line), bounded in time.
#pragma once

#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "launch/process.hpp"

namespace doblab::cli {

// args followed by `--set O` for each override.
Args with_sets(Args args, const std::vector<std::string>& overrides);

struct InProcessExit {
  int code = -1;      // cmd_simulate's exit code; -1 when it threw
  std::string error;  // what it threw, else empty
  // "exit N", or "error: WHAT" when it threw
  std::string describe() const;
};

// `doblab simulate ARGS` (without the command word); its standard output, and on failure
// describe(), go to `log`.
InProcessExit simulate_in_process(const Args& args, const std::string& log);

// `doblab ARGS` as a child, stdout and stderr to `log`; past `timeout_s` SIGTERM lets `doblab
// run` stop its nodes, SIGKILL 15 s later.
ChildExit doblab_child(const Args& args, const std::string& log, double timeout_s);

}  // namespace doblab::cli
