// Scenario loading and validation (docs/design.md §5).
// Every error names the file (or the --set override), the line, the key path and what was
// expected, e.g. "fig6.yaml:14: controller.dob.bandwidth: expected a number > 0, got -5".
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "core/scenario/scenario.hpp"

namespace doblab {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `overrides` are "key.path=value" strings (value parsed as YAML, so `null`, `[1, 2]` and
// `{a: 1}` work). Throws ConfigError.
// `path` may also be a shipped scenario's bare name (no '/', no such file here): `fig5`,
// `fig6_regulation.yaml`, `latency_spike` resolve to config/paper/ or config/scenarios/ of the
// data directory (core/base/install_layout.hpp: the source tree or <prefix>/share/doblab).
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});
std::string resolve_scenario_path(const std::string& path);
Scenario load_scenario_from_string(const std::string& yaml_text, const std::string& display_name,
                                   const std::vector<std::string>& overrides = {});

// Where a checked scenario's value of `key_path` ("controller.pd.kp") was written, for a message
// about a limit found after loading: "--set controller.pd.kp=1e13" when an override wrote it,
// else "file:line" of the key in the file, else "file" (the default applied).
// Notes, not errors, for values far outside what servo drives are (a units slip: inertia in
// g·cm², a duration in ms): an inertia above 1 kg·m², a run above 1e6 samples (with the size of
// its trajectory.csv). Empty when nothing is implausible.
std::vector<std::string> plausibility_notes(const Scenario& s);

// Commands and nodes that handle one axis refuse a scenario with robot: (ConfigError naming the
// file and `what`); docs/design.md §12 lists what runs several axes.
void require_one_axis(const Scenario& s, const std::string& what);

std::string key_location(const std::string& path, const std::vector<std::string>& overrides,
                         const std::string& key_path);

}  // namespace doblab
