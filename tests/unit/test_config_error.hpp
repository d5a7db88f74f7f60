// The ConfigError a load throws, for the tests of exact config messages (not a test file itself).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "core/scenario/config.hpp"

namespace doblab::test {

// The message of the ConfigError that `load()` throws; "" and a test failure when it throws none
// (`what` names the input in that failure).
template <class Load>
std::string config_error_of(Load&& load, const std::string& what) {
  try {
    load();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << what;
  return "";
}

}  // namespace doblab::test
