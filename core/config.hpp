// Scenario loading and validation (DESIGN.md §5).
// Every error names the file (or the --set override), the line, the key path and what was
// expected, e.g. "fig6.yaml:14: controller.dob.bandwidth: expected a number > 0, got -5".
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "core/scenario.hpp"

namespace doblab {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `overrides` are "key.path=value" strings (value parsed as YAML, so `null`, `[1, 2]` and
// `{a: 1}` work). Throws ConfigError.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});
Scenario load_scenario_from_string(const std::string& yaml_text, const std::string& display_name,
                                   const std::vector<std::string>& overrides = {});

}  // namespace doblab
