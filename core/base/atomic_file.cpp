#include "core/base/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "core/base/utf8.hpp"

namespace doblab {
namespace {
constexpr std::size_t kBufferBytes = 64 * 1024;

// 0, or the errno of the write(2) that failed.
int write_fully(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (w == 0) return EIO;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return 0;
}
}  // namespace

void write_all(int fd, const char* data, std::size_t n, const std::string& shown) {
  if (const int err = write_fully(fd, data, n)) throw OutputError(shown + ": write failed: " + std::strerror(err));
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  const auto slash = path_.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path_ : path_.substr(slash + 1);
  std::string pattern = dir + "." + base + ".tmp-XXXXXX";
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  fd_ = ::mkostemp(buf.data(), O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    throw OutputError(printable(path_) + ": cannot create: " + std::strerror(err));
  }
  temp_ = buf.data();
  ::fchmod(fd_, 0644);  // mkstemp makes 0600; outputs are ordinary readable files
  buffer_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicFile::fail(const std::string& what, int err) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temp_.c_str());
  temp_.clear();
  throw OutputError(printable(path_) + ": " + what + ": " + std::strerror(err));
}

void AtomicFile::flush() {
  if (buffer_.empty()) return;
  if (fd_ < 0) throw OutputError(printable(path_) + ": write after failure or commit");
  if (const int err = write_fully(fd_, buffer_.data(), buffer_.size())) fail("write failed", err);
  buffer_.clear();
}

void AtomicFile::write(std::string_view text) {
  if (buffer_.size() + text.size() > kBufferBytes) flush();
  if (text.size() >= kBufferBytes) {
    if (fd_ < 0) throw OutputError(printable(path_) + ": write after failure or commit");
    if (const int err = write_fully(fd_, text.data(), text.size())) fail("write failed", err);
    return;
  }
  buffer_.append(text);
}

void AtomicFile::commit(bool durable) {
  flush();
  if (fd_ < 0) throw OutputError(printable(path_) + ": commit after failure or commit");
  if (durable && ::fsync(fd_) != 0) fail("fsync failed", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(temp_.c_str());
    temp_.clear();
    throw OutputError(printable(path_) + ": close failed: " + std::strerror(err));
  }
  if (::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp_.c_str());
    temp_.clear();
    throw OutputError(printable(path_) + ": rename failed: " + std::strerror(err));
  }
  committed_ = true;
}

}  // namespace doblab
