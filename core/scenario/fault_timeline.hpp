// The fault timeline of a scenario (`faults:`, docs/design.md §8): timed faults that take effect at
// sample boundaries, k = round(t/T_s). Windows act on samples k_from ≤ k < k_to; instants at k_at.
// Plant-side faults (link, sensor, load, plant parameters) are applied by the plant engine in
// every mode; process faults (controller/monitor freeze, crash, restart) are executed by the
// launcher, and in lockstep the plant holds simulated time at their sample until they are done,
// so a lockstep run equals `simulate` (which models them) bit for bit.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/model/delay_params.hpp"

namespace doblab {

enum class FaultKind {
  delay,                   // window: the path's delay replaced by {samples, fraction, jitter}
  loss,                    // window: each sample on the path lost with probability `rate` (1 = partition)
  sensor_freeze,           // window: q, v held at their last values before the window
  sensor_bias,             // window: q += position, v += velocity
  sensor_noise,            // window: q += N(0, position_std²), v += N(0, velocity_std²)
  load_pulse,              // window: load torque += torque (N·m)
  inertia_change,          // instant: J_m ← value from k_at on (α changes)
  torque_constant_change,  // instant: K_τ ← value from k_at on
  current_limit_change,    // instant: amplifier limit ← value (A; null = none) from k_at on
  controller_freeze,       // window: the controller process is stopped (SIGSTOP … SIGCONT)
  controller_crash,        // instant: the controller process is killed (SIGKILL)
  controller_restart,      // instant: a new controller process, memory cold | warm (checkpoint)
  monitor_crash,           // instant: the monitor process is killed
  monitor_restart,         // instant: a new monitor process resumes the record
  payload_change,          // instant: the arm's tip payload ← value (kg) from k_at on (docs/design.md §12)
};
enum class FaultPath { state, command, both };
enum class RestartMemory { cold, warm };

const char* to_string(FaultKind);
const char* to_string(FaultPath);
const char* to_string(RestartMemory);
bool is_window(FaultKind);
bool is_process_fault(FaultKind);  // executed by the launcher

struct Fault {
  FaultKind kind = FaultKind::delay;
  std::size_t index = 0;   // position in `faults:` (events, RNG streams)
  double from = 0.0;       // s, as written (`at` for instants)
  double to = 0.0;         // s (windows; = from for instants)
  std::int64_t k_from = 0;
  std::int64_t k_to = 0;   // exclusive; = k_from for instants
  // delay
  FaultPath path = FaultPath::both;
  DelayParams delay;
  // loss
  double rate = 0.0;
  // sensor_bias (rad, rad/s) and sensor_noise (standard deviations)
  double position = 0.0, velocity = 0.0;
  double position_std = 0.0, velocity_std = 0.0;
  // load_pulse (N·m)
  double torque = 0.0;
  // inertia_change, torque_constant_change, current_limit_change, payload_change
  std::optional<double> value;
  // controller_restart
  RestartMemory memory = RestartMemory::cold;
  // a robot's joint the fault is about (docs/design.md §12); none: the whole robot (payload_change)
  // or the single axis
  std::optional<std::size_t> axis;

  bool active_at(std::int64_t k) const { return k >= k_from && k < k_to; }
  bool on_path(FaultPath p) const { return path == FaultPath::both || path == p; }
};

// One process-fault action of the launcher at sample k (a freeze window gives two: stop, resume).
enum class ProcessAction { stop, resume, kill, restart_cold, restart_warm };
struct ProcessStep {
  std::int64_t k = 0;
  std::size_t fault = 0;        // index in `faults:`
  std::string node;             // "controller" | "monitor"
  ProcessAction action = ProcessAction::kill;
};
const char* to_string(ProcessAction);

struct FaultTimeline {
  std::vector<Fault> faults;  // in file order

  bool empty() const { return faults.empty(); }
  // The launcher's process actions in order of k (then file order).
  std::vector<ProcessStep> process_steps() const;
  bool has_process_faults() const;
  bool has_warm_restart() const;
  // Is the controller answering states at sample k (not crashed, not frozen)?
  bool controller_up(std::int64_t k) const;
  // Is the monitor recording at sample k?
  bool monitor_up(std::int64_t k) const;
  // A monitor restarted with its record holding samples before k: is a controller running
  // when it comes back (the first monitor_restart at or after k; at k itself when none)? A
  // restarted monitor waits for the controller only then (a crash for good leaves none).
  bool controller_up_at_monitor_restart(std::int64_t k) const;
  // The samples [first, second) in which the controller answers no state (crashed or frozen),
  // sorted and disjoint; `samples` closes a crash that is never followed by a restart.
  std::vector<std::pair<std::int64_t, std::int64_t>> controller_down(std::int64_t samples) const;
};

}  // namespace doblab
