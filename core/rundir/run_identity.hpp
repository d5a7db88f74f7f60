// What every run directory holds besides the results (docs/design.md §6): scenario.resolved.yaml
// (every key after --set, defaults included) and run.json (run id, scenario digest, doblab
// version, command), so that a result can always be traced to exactly what produced it.
#pragma once

#include <string>

#include "core/scenario/scenario.hpp"

namespace doblab {

// run_id "" = none (simulate). Throws std::runtime_error naming the file on a failed write.
void write_run_identity(const std::string& dir, const Scenario& s, const std::string& run_id, const std::string& digest,
                        const std::string& command = "run");
// The resolved scenario as YAML text (loadable again by `doblab simulate`).
std::string resolved_yaml(const Scenario& s);

}  // namespace doblab
