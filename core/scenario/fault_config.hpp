// Reading and validating `faults:` (docs/design.md §8): every entry like every other key (file:line:
// key path: expected …), windows at least one sample long and starting inside the run, no two
// overlapping windows of the same kind (and path), and process faults in an order a process can
// follow (crash only when up, restart only when down, a freeze only while up).
#pragma once

#include "core/scenario/config_reader.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab {

// Reads top-level `faults` of `top` into s.faults; needs s.sample_time, s.duration and
// s.controller.standby already read. Throws ConfigError.
void read_faults(config::MapReader& top, Scenario& s);

}  // namespace doblab
