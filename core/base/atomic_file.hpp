// An output file that is either written completely or not at all: bytes go to a temporary file
// in the same directory (so the final rename(2) is atomic), every write(2) and close(2) is
// checked, and only commit() renames it over the target. A failure throws OutputError naming
// the path and the system's error text (strerror), e.g. "runs/x/trajectory.csv: write failed:
// No space left on device"; the temporary file is removed and an older target stays intact.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace doblab {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// write(2) until all `n` bytes are out (EINTR and short writes retried); throws OutputError
// "<shown>: write failed: <strerror>".
void write_all(int fd, const char* data, std::size_t n, const std::string& shown);

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);  // creates the temporary file; throws OutputError
  ~AtomicFile();                          // without commit(): removes the temporary file
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view text);  // buffered (64 KiB)
  // Flush, optionally fsync, close, rename onto the path; every step checked.
  void commit(bool durable = false);
  const std::string& path() const { return path_; }

 private:
  void flush();
  [[noreturn]] void fail(const std::string& what, int err);

  std::string path_, temp_;
  int fd_ = -1;
  std::string buffer_;
  bool committed_ = false;
};

}  // namespace doblab
