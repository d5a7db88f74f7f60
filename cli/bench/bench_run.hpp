// One `doblab run` measured by `doblab bench`: the real launcher as a subprocess (so every node
// is started, matched and stopped as a user's run is), on the doblab domain, in a fresh directory
// removed afterwards, bounded in time. Its figures come from the monitor's summary.json, or
// without a monitor (--no-monitor) from the plant's end record in plant.log
// ("doblab-plant: done: {...}"). The lockstep and realtime cases (bench_lockstep, bench_realtime)
// are made of these.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/bench/bench_context.hpp"

namespace doblab::bench {

struct RunCase {
  std::string tag;                 // names the directory and the errors
  std::string config;              // the scenario; "" = the bench's (--config)
  std::vector<std::string> sets;   // --set key=value (duration= is added)
  bool monitor = true;             // false: --no-monitor
  double duration = 0.0;           // s (simulated in lockstep)
  double run_bound = 0.0;          // the launcher's --timeout; the wait is 15 s longer
  std::vector<std::string> extra;  // more arguments of `doblab run`
  // Runs on a thread next to the run, given the launcher's log; its JSON is the result's "beside".
  std::function<nlohmann::json(const std::string& launcher_log)> while_running;
};

// {wall_seconds, samples, diverged, steps_per_second, loop_seconds, plant, [beside], [timing],
// [controller], [axes: a robot's per joint {plant, timing}]}, or {error} (then an error of the result; a diverged loop is one too).
nlohmann::json doblab_run(Context& ctx, const RunCase& c);

}  // namespace doblab::bench
