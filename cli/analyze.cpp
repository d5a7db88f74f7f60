#include <iostream>

#include "cli/commands.hpp"

namespace doblab::cli {

int cmd_analyze(const Args&) {
  std::cerr << "doblab analyze: not available in this build yet\n";
  return 1;
}

}  // namespace doblab::cli
