#include <iostream>

#include "cli/commands.hpp"

namespace doblab::cli {

int cmd_bench(const Args&) {
  std::cerr << "doblab bench: not available in this build yet\n";
  return 1;
}

}  // namespace doblab::cli
