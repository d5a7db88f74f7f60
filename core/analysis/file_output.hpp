// Checked output files: the whole content is written to PATH.tmp.<pid>, flushed (fsync), closed
// and renamed over PATH, and every step is checked, so a full disk or an unwritable directory is
// an error naming the path and the errno text — never a truncated file reported as written.
#pragma once

#include <stdexcept>
#include <string>

namespace doblab::analysis {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws OutputError("cannot write PATH: <strerror>").
void write_file_checked(const std::string& path, const std::string& content);

}  // namespace doblab::analysis
