// Child processes of the CLI (launcher, bench): fork/exec with redirected output, and the small
// file helpers for reading what they left.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace doblab::cli {

// Starts `exe args...`; stdout goes to out_path and stderr to err_path ("" = inherit; the same
// path for both = one file, opened once). Throws on fork failure; a failed exec exits 127.
pid_t spawn_process(const std::string& exe, const std::vector<std::string>& args, const std::string& out_path,
                    const std::string& err_path);
std::string read_text_file(const std::string& path);
// The last `bytes` of a file, "..."-prefixed when cut.
std::string tail_of_file(const std::string& path, std::size_t bytes);

}  // namespace doblab::cli
