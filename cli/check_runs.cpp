#include "cli/check_runs.hpp"

#include <fstream>
#include <iostream>
#include <sstream>

#include "core/base/utf8.hpp"

namespace doblab::cli {

Args with_sets(Args args, const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    args.push_back("--set");
    args.push_back(o);
  }
  return args;
}

std::string InProcessExit::describe() const {
  return error.empty() ? "exit " + std::to_string(code) : "error: " + printable(error);
}

InProcessExit simulate_in_process(const Args& args, const std::string& log) {
  std::ostringstream captured;
  std::streambuf* saved = std::cout.rdbuf(captured.rdbuf());
  InProcessExit r;
  try {
    r.code = cmd_simulate(args);
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  std::cout.rdbuf(saved);
  std::ofstream(log) << captured.str() << (r.code == 0 ? "" : r.describe() + "\n");
  return r;
}

ChildExit doblab_child(const Args& args, const std::string& log, double timeout_s) {
  const pid_t pid = spawn_process(sibling_executable("doblab"), args, log, log);
  return wait_child(pid, timeout_s, 15.0);
}

}  // namespace doblab::cli
