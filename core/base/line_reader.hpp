// LineReader: a file read line by line through one fixed buffer, so memory is O(max_line)
// however long the file (a run's record, events.jsonl). next() classifies what comes:
//   line      a complete line, ended by '\n' (given without it)
//   torn      the file's last bytes, not ended by '\n' (a write cut short by a kill)
//   too_long  a line of more than max_line bytes; it is skipped up to its newline and reading
//             goes on (the caller decides whether that is an error)
//   end       nothing more
// number() is the 1-based line number of what next() returned last, begin_offset()/end_offset()
// its byte range in the file (end_offset() is after its newline).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace doblab {

// A line over a reader's bound, named as path:line (for the callers that reject it).
class LineTooLong : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class LineReader {
 public:
  enum class Status { line, torn, too_long, end };

  // Opens `path` (is_open() says whether it could); a read error later throws std::runtime_error.
  LineReader(std::string path, std::size_t max_line);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  bool is_open() const { return fd_ >= 0; }
  // The path exists but is no regular file (a FIFO, device, directory): not opened, not read.
  bool not_regular() const { return not_regular_; }
  // `line` stays valid until the next call (empty for too_long).
  Status next(std::string_view& line);
  std::int64_t number() const { return number_; }
  std::uint64_t begin_offset() const { return begin_; }
  std::uint64_t end_offset() const { return end_; }
  std::size_t max_line() const { return max_line_; }
  const std::string& path() const { return path_; }
  // "PATH:N: a line longer than MAX bytes" for the line next() returned last.
  std::string too_long_message() const;

 private:
  bool fill();  // reads more after compacting; false at end of file
  std::string path_;
  std::size_t max_line_;
  int fd_ = -1;
  std::vector<char> buf_;
  std::size_t pos_ = 0, len_ = 0;  // unread bytes are buf_[pos_, len_)
  std::uint64_t base_ = 0;         // file offset of buf_[0]
  bool eof_ = false;
  bool not_regular_ = false;
  std::int64_t number_ = 0;
  std::uint64_t begin_ = 0, end_ = 0;
};

}  // namespace doblab
