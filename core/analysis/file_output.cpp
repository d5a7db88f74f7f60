#include "core/analysis/file_output.hpp"

namespace doblab::analysis {

void write_file_checked(const std::string& path, const std::string& content) {
  try {
    AtomicFile f(path);
    f.write(content);
    f.commit(true);
  } catch (const doblab::OutputError& e) {
    throw OutputError(std::string("cannot write ") + e.what());
  }
}

}  // namespace doblab::analysis
