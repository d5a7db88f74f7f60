#include "launch/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/base/install_layout.hpp"

namespace doblab::cli {

namespace {
int open_for_output(const std::string& path) { return ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644); }

void redirect_to(int fd, int target) {
  if (fd < 0) return;
  ::dup2(fd, target);
}
}  // namespace

std::string sibling_executable(const std::string& name) { return (doblab::bin_dir() / name).string(); }

pid_t spawn_process(const std::string& exe, const std::vector<std::string>& args, const std::string& out_path,
                    const std::string& err_path) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    const int out = out_path.empty() ? -1 : open_for_output(out_path);
    const int err = err_path.empty() ? -1 : (err_path == out_path ? out : open_for_output(err_path));
    redirect_to(out, STDOUT_FILENO);
    redirect_to(err, STDERR_FILENO);
    ::execv(exe.c_str(), argv.data());
    std::fprintf(stderr, "doblab: cannot execute %s: %s\n", exe.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  return pid;
}

std::string ChildExit::describe() const {
  if (interrupted) return "interrupted";
  if (timed_out) return "exceeded its time bound and was killed";
  if (exit_code < 0) return "killed by a signal";
  return "exit code " + std::to_string(exit_code);
}

ChildExit wait_child(pid_t pid, double timeout_s, double grace_s, const std::atomic<int>* interrupt) {
  ChildExit f;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  int status = 0;
  bool reaped = false, signalled = false, killed = false;
  double kill_at = 0.0;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      reaped = true;
      break;
    }
    if (r < 0 && errno != EINTR) break;  // not our child (any more): nothing to reap
    const double t = elapsed();
    const bool interrupted = interrupt && interrupt->load() != 0;
    if (!signalled && (t > timeout_s || interrupted)) {
      f.interrupted = interrupted;
      f.timed_out = !interrupted;
      signalled = true;
      kill_at = t + grace_s;
      if (grace_s > 0.0) ::kill(pid, SIGTERM);
    }
    if (signalled && !killed && t >= kill_at) {
      ::kill(pid, SIGKILL);
      killed = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  f.seconds = elapsed();
  if (reaped && WIFEXITED(status)) f.exit_code = WEXITSTATUS(status);
  if (reaped && WIFSIGNALED(status)) f.signal = WTERMSIG(status);
  return f;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string tail_of_file(const std::string& path, std::size_t bytes) {
  const std::string s = read_text_file(path);
  return s.size() > bytes ? "..." + s.substr(s.size() - bytes) : s;
}

}  // namespace doblab::cli
