#include <iostream>

#include "cli/commands.hpp"

namespace doblab::cli {

int cmd_run(const Args&) {
  std::cerr << "doblab run: not available in this build yet\n";
  return 1;
}

}  // namespace doblab::cli
