// Reading an input file (a scenario, a profile) safely: the path must name a regular file —
// a FIFO, device, socket or directory is refused before anything opens it (a FIFO would block
// forever), a symlink loop or an over-long path is an error, not an exception — and at most
// `max_bytes` are read.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace doblab {

// Why `path` cannot be read as a regular file ("file not found", "is a FIFO (named pipe)", …),
// or nullopt when it can be opened.
std::optional<std::string> regular_file_problem(const std::string& path);

struct FileText {
  std::string text;
  std::optional<std::string> error;  // set on failure; `text` is then empty
};

// The whole file, or an error: not a regular file, unreadable, or larger than max_bytes.
// Opens with O_NONBLOCK and checks the opened descriptor again (fstat), so a file swapped for a
// FIFO between the check and the open cannot block either.
FileText read_regular_file(const std::string& path, std::size_t max_bytes);

}  // namespace doblab
