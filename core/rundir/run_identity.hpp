// What every run directory holds besides the results (docs/design.md §6): scenario.resolved.yaml
// (every key after --set, defaults included) and run.json (run id, scenario digest, doblab
// version, command), so that a result can always be traced to exactly what produced it.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "core/scenario/scenario.hpp"

namespace doblab {

// run_id "" = none (simulate). Throws std::runtime_error naming the file on a failed write.
void write_run_identity(const std::string& dir, const Scenario& s, const std::string& run_id, const std::string& digest,
                        const std::string& command = "run");
// The resolved scenario as YAML text (loadable again by `doblab simulate`).
std::string resolved_yaml(const Scenario& s);

// A directory that already holds a finished run (its summary.json: every run writes it at its
// end) is not written into again: `doblab simulate` and `doblab run` refuse it with this text
// ("DIR holds a finished run (doblab simulate) of fig5.yaml: …"), nullopt when it holds none.
std::optional<std::string> finished_run_in(const std::string& dir);
// Files of different runs in one directory (copied together by hand): run.json's run id and
// scenario digest against summary.json's and the run id of events.jsonl's `mode` event. The
// text names the files and both ids; nullopt when they agree or there is no run.json to compare.
std::optional<std::string> mixed_run_files(const std::string& dir);

// --force: removes doblab's files of a run from `dir` (the record's files of docs/record.md,
// the nodes' logs, their leftover temporaries) and nothing else; returns how many.
std::size_t clear_run_files(const std::string& dir);

}  // namespace doblab
