// Checked output files for the analysis tools: the whole content goes through AtomicFile
// (core/base/atomic_file.hpp: temporary file, every write checked, fsync, close, rename), so a full
// disk or an unwritable directory is an OutputError "cannot write PATH: <step>: <strerror>" —
// never a truncated file reported as written.
#pragma once

#include <string>

#include "core/base/atomic_file.hpp"

namespace doblab::analysis {

using OutputError = doblab::OutputError;

// Throws OutputError naming the path and the errno text.
void write_file_checked(const std::string& path, const std::string& content);

}  // namespace doblab::analysis
