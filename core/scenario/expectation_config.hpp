// Reading and validating `expect:` (core/scenario/expectations.hpp) like every other key: file:line:key
// path: expected …, unknown keys rejected with a "did you mean".
#pragma once

#include "core/scenario/config_reader.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab {

// Reads top-level `expect` of `top` into s.expect; needs s.sample_time and s.duration already
// read. Throws ConfigError.
void read_expectations(config::MapReader& top, Scenario& s);

// Event kinds the nodes and the launcher write to events.jsonl; an `events:` key that is none of
// them but within typo distance of one is an error (other names are accepted: the set grows).
extern const std::vector<std::string> kKnownEventKinds;

}  // namespace doblab
