#include "core/base/run_dir_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace doblab {

std::optional<std::string> lock_run_dir(const std::string& dir) {
  const std::string path = dir + "/.doblab-run.lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) return path + ": " + std::strerror(errno);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK) return "another doblab run or simulate is writing into " + dir + " (choose another --out)";
    return path + ": " + std::strerror(err);
  }
  return std::nullopt;  // fd kept open: the lock lasts as long as the process
}

}  // namespace doblab
