#include <iostream>

#include "cli/commands.hpp"

namespace doblab::cli {

int cmd_design(const Args&) {
  std::cerr << "doblab design: not available in this build yet\n";
  return 1;
}

}  // namespace doblab::cli
