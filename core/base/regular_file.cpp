#include "core/base/regular_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace doblab {
namespace {

std::optional<std::string> kind_problem(mode_t mode) {
  if (S_ISREG(mode)) return std::nullopt;
  if (S_ISDIR(mode)) return "is a directory, expected a regular file";
  if (S_ISFIFO(mode)) return "is a FIFO (named pipe), expected a regular file";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "is a device, expected a regular file";
  if (S_ISSOCK(mode)) return "is a socket, expected a regular file";
  return "is not a regular file";
}

std::string errno_problem(int err) {
  switch (err) {
    case ENOENT: return "file not found";
    case ELOOP: return "too many levels of symbolic links (a symlink loop?)";
    case ENAMETOOLONG: return "path too long";
    case ENOTDIR: return "a component of the path is not a directory";
    case EACCES: return "permission denied";
    default: return std::strerror(err);
  }
}

}  // namespace

std::optional<std::string> regular_file_problem(const std::string& path) {
  if (path.empty()) return "empty path";
  if (path.find('\0') != std::string::npos) return "path contains a NUL byte";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno_problem(errno);
  return kind_problem(st.st_mode);
}

FileText read_regular_file(const std::string& path, std::size_t max_bytes) {
  FileText out;
  if (auto p = regular_file_problem(path)) {
    out.error = *p;
    return out;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    out.error = "cannot open: " + errno_problem(errno);
    return out;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    out.error = "cannot stat: " + errno_problem(errno);
  } else if (auto p = kind_problem(st.st_mode)) {
    out.error = *p;
  } else if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    out.error = "file too large (" + std::to_string(st.st_size) + " bytes, at most " + std::to_string(max_bytes) + ")";
  } else {
    char buf[65536];
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n < 0) {
        if (errno == EINTR) continue;
        out.error = "read failed: " + errno_problem(errno);
        break;
      }
      if (n == 0) break;
      out.text.append(buf, static_cast<std::size_t>(n));
      if (out.text.size() > max_bytes) {  // the file grew while we read it
        out.error = "file too large (more than " + std::to_string(max_bytes) + " bytes)";
        break;
      }
    }
  }
  ::close(fd);
  if (out.error) out.text.clear();
  return out;
}

}  // namespace doblab
