// An input a user can correct (a flag, a value, a busy run directory): the commands print its
// message and exit 2 (cli/commands.hpp). Thrown by the CLI and by the launcher it drives.
#pragma once

#include <stdexcept>

namespace doblab {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace doblab
