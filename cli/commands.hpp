// doblab subcommands. Each returns the process exit code: 0 ok, 1 runtime failure,
// 2 bad input (usage, configuration).
#pragma once

#include <string>
#include <vector>

#include "core/rundir/mcap_export.hpp"

namespace doblab::cli {

using Args = std::vector<std::string>;

int cmd_simulate(const Args& args);
int cmd_run(const Args& args);
int cmd_analyze(const Args& args);
int cmd_design(const Args& args);
int cmd_bench(const Args& args);
int cmd_demo(const Args& args);
int cmd_runs(const Args& args);
int cmd_sweep(const Args& args);
int cmd_profile(const Args& args);
int cmd_discovery_server(const Args& args);  // cli/profile.cpp
int cmd_dashboard(const Args& args);
int cmd_plot(const Args& args);
int cmd_check(const Args& args);
int cmd_export(const Args& args);
// `simulate|run --mcap FILE`: the finished run directory `dir` exported (cli/export.cpp); 0 or 1.
int write_mcap(const std::string& dir, const std::string& mcap, const std::string& who);
// The export as `doblab export` does it: /doblab/predicted from the run's scenario.resolved.yaml
// (one axis); `note` says why it is absent. compression "" or "zstd". Throws McapExportError.
McapExportStats export_run_mcap(const std::string& dir, const std::string& mcap, const std::string& compression,
                                std::string& note);
int cmd_scenarios(const Args& args);

}  // namespace doblab::cli
