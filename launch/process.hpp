// Child processes of the CLI (launcher, bench): where doblab's executables are, fork/exec with
// redirected output, a bounded wait that always reaps, and the small file helpers for reading
// what they left.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <string>
#include <vector>

namespace doblab::cli {

// doblab's executable `name` ("doblab", "doblab-plant", "doblab-pingpong"...): a sibling of the
// running one, installed or in the build tree (doblab::bin_dir()). Existence is not checked.
std::string sibling_executable(const std::string& name);

// Starts `exe args...`; stdout goes to out_path and stderr to err_path ("" = inherit; the same
// path for both = one file, opened once). Throws on fork failure; a failed exec exits 127.
pid_t spawn_process(const std::string& exe, const std::vector<std::string>& args, const std::string& out_path,
                    const std::string& err_path);

// How a child waited for by wait_child ended.
struct ChildExit {
  int exit_code = -1;        // WEXITSTATUS; -1 when it did not exit normally (signal, not reaped)
  int signal = 0;            // WTERMSIG when a signal ended it, else 0
  bool timed_out = false;    // it exceeded the time bound and was signalled
  bool interrupted = false;  // *interrupt became non-zero first and it was signalled
  double seconds = 0.0;      // from the call until it was reaped
  bool ok() const { return exit_code == 0 && !timed_out && !interrupted; }
  std::string describe() const;  // "exit code 3", "killed by a signal", "interrupted"...
};

// Waits for child `pid` at most `timeout_s`, or until `interrupt` (if given) is non-zero; then
// SIGTERM and, `grace_s` later, SIGKILL (grace_s <= 0: SIGKILL at once). Always reaps it; polls
// every 5 ms.
ChildExit wait_child(pid_t pid, double timeout_s, double grace_s = 5.0, const std::atomic<int>* interrupt = nullptr);

std::string read_text_file(const std::string& path);
// The last `bytes` of a file, "..."-prefixed when cut.
std::string tail_of_file(const std::string& path, std::size_t bytes);

}  // namespace doblab::cli
