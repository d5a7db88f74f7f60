#include "core/base/line_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace doblab {

namespace {
constexpr std::size_t kChunk = 64 * 1024;
}

// The buffer holds a whole line of max_line bytes and its newline, and reads at least kChunk.
LineReader::LineReader(std::string path, std::size_t max_line)
    : path_(std::move(path)), max_line_(max_line), buf_(std::max(max_line + 1, kChunk)) {
  // Only a regular file is read: a FIFO or device is not even opened (stat first), and
  // O_NONBLOCK with fstat covers a swap between the two.
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    not_regular_ = true;
    return;
  }
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd_ >= 0 && (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode))) {
    ::close(fd_);
    fd_ = -1;
    not_regular_ = true;
  }
}

LineReader::~LineReader() {
  if (fd_ >= 0) ::close(fd_);
}

std::string LineReader::too_long_message() const {
  return path_ + ":" + std::to_string(number_) + ": a line longer than " + std::to_string(max_line_) + " bytes";
}

bool LineReader::fill() {
  if (eof_ || fd_ < 0) return false;
  if (pos_ > 0) {  // compact: the unread bytes move to the front
    std::memmove(buf_.data(), buf_.data() + pos_, len_ - pos_);
    base_ += pos_;
    len_ -= pos_;
    pos_ = 0;
  }
  while (true) {
    const ssize_t n = ::read(fd_, buf_.data() + len_, buf_.size() - len_);
    if (n > 0) {
      len_ += static_cast<std::size_t>(n);
      return true;
    }
    if (n == 0) {
      eof_ = true;
      return false;
    }
    if (errno != EINTR) throw std::runtime_error(path_ + ": cannot read: " + std::strerror(errno));
  }
}

LineReader::Status LineReader::next(std::string_view& line) {
  line = {};
  std::size_t scanned = 0;  // bytes of buf_[pos_, len_) known to hold no newline
  while (true) {
    const char* from = buf_.data() + pos_ + scanned;
    const auto* nl = static_cast<const char*>(std::memchr(from, '\n', len_ - pos_ - scanned));
    if (nl) {
      const std::size_t n = static_cast<std::size_t>(nl - (buf_.data() + pos_));
      ++number_;
      begin_ = base_ + pos_;
      end_ = begin_ + n + 1;
      const Status st = n > max_line_ ? Status::too_long : Status::line;
      if (st == Status::line) line = std::string_view(buf_.data() + pos_, n);
      pos_ += n + 1;
      return st;
    }
    scanned = len_ - pos_;
    if (scanned > max_line_) break;  // no newline within the bound: skip the rest of the line
    if (fill()) continue;  // room is left: scanned <= max_line < buf_.size()
    // end of file
    if (len_ == pos_) return Status::end;
    ++number_;
    begin_ = base_ + pos_;
    end_ = base_ + len_;
    line = std::string_view(buf_.data() + pos_, len_ - pos_);
    pos_ = len_;
    return Status::torn;
  }
  ++number_;
  begin_ = base_ + pos_;
  pos_ = len_;
  while (true) {
    if (!fill()) {
      end_ = base_ + len_;
      return Status::too_long;
    }
    const auto* nl = static_cast<const char*>(std::memchr(buf_.data(), '\n', len_));
    if (nl) {
      pos_ = static_cast<std::size_t>(nl - buf_.data()) + 1;
      end_ = base_ + pos_;
      return Status::too_long;
    }
    pos_ = len_;
  }
}

}  // namespace doblab
