// Runs a helper script (plots) as /usr/bin/python3 SCRIPT ARGS... — spawned with an argv by
// posix_spawn, never through a shell, so paths with quotes, `;`, `$()` or newlines stay data.
// The child's stdout goes to our stderr (the CLI's stdout is the report or the JSON).
#pragma once

#include <string>
#include <vector>

namespace doblab::cli {

struct ScriptResult {
  bool started = false;    // posix_spawn succeeded
  bool timed_out = false;  // killed after the time limit
  int exit_code = -1;      // exit status, -1 when killed by a signal
  std::string error;       // why it did not start
  bool ok() const { return started && !timed_out && exit_code == 0; }
};

// Waits at most `timeout_seconds`, then kills the child (by its pid) and reports timed_out.
ScriptResult run_python_script(const std::string& python, const std::string& script,
                               const std::vector<std::string>& args, double timeout_seconds = 300.0);

// Why a plot script failed, for its warning: "timed out", "exit N; matplotlib imports, see the
// script's messages above" (an unwritable or full output directory, a bad input) or "exit N;
// python3-matplotlib is not installed", found by importing it.
std::string script_failure(const std::string& python, const ScriptResult& r);

}  // namespace doblab::cli
