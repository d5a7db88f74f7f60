#include "cli/python_script.hpp"

#include <spawn.h>
#include <unistd.h>

#include <cstring>

#include "launch/process.hpp"

extern char** environ;

namespace doblab::cli {

ScriptResult run_python_script(const std::string& python, const std::string& script,
                               const std::vector<std::string>& args, double timeout_seconds) {
  ScriptResult r;
  std::vector<std::string> words{python, script};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    r.error = std::string("cannot execute ") + python + ": " + std::strerror(rc);
    return r;
  }
  r.started = true;
  const ChildExit f = wait_child(pid, timeout_seconds, 0.0);  // past the limit: SIGKILL at once
  r.timed_out = f.timed_out;
  r.exit_code = f.exit_code;
  return r;
}

std::string script_failure(const std::string& python, const ScriptResult& r) {
  if (!r.started) return r.error;
  if (r.timed_out) return "timed out";
  const bool matplotlib = run_python_script(python, "-c", {"import matplotlib"}, 60.0).ok();
  return "exit " + std::to_string(r.exit_code) +
         (matplotlib ? "; matplotlib imports, so the script's messages above say why (an unwritable or full output "
                       "directory, an unreadable input)"
                     : "; python3-matplotlib is not installed");
}

}  // namespace doblab::cli
