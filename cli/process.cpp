#include "cli/process.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace doblab::cli {

namespace {
int open_for_output(const std::string& path) { return ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644); }

void redirect_to(int fd, int target) {
  if (fd < 0) return;
  ::dup2(fd, target);
}
}  // namespace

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
