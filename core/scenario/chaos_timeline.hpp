// Random valid fault timelines for the lockstep property "a lockstep run equals `simulate` byte
// for byte" (docs/faults.md, `doblab check --chaos`). Timeline i of seed S is a pure function of
// (S, i) and the base scenario's length: the same on every machine, so a failure is reproduced by
// its seed and index alone. Each timeline draws, for a run of n samples:
//   windows   0–6 of delay (0–30 samples, a fraction, jitter), loss (rate up to 1 = partition),
//             sensor_freeze, sensor_bias, sensor_noise and load_pulse, 1–80 samples long; windows
//             of different kinds overlap freely, two of one kind (and meeting paths) never;
//   instants  0–2 of inertia_change, torque_constant_change, current_limit_change;
//   processes none, a controller freeze, a crash and a cold or warm restart, a freeze then a crash
//             and restart, or a crash for good; a monitor crash and restart before any
//             controller crash (see monitor() in the .cpp); with a hot standby
//             (one timeline in five) only a crash of the primary;
// all between 5 % and 95 % of the run, written in shuffled order (the file order is not time).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/scenario/scenario.hpp"

namespace doblab {

struct ChaosTimeline {
  std::string faults;              // a YAML flow sequence, the value of `faults`
  bool standby = false;            // controller.standby
  std::vector<std::string> kinds;  // the kinds drawn, in file order (for the report)
  // The `--set` overrides that put this timeline on the base scenario.
  std::vector<std::string> overrides() const;
};

// Timeline `index` of `seed` for `base` (its samples, sample time, inertia and torque constant).
ChaosTimeline chaos_timeline(const Scenario& base, std::uint64_t seed, std::uint64_t index);

// The built-in base of `doblab check --chaos`: Fig. 6-like regulation at T_s = 1 ms for 0.4 s
// (400 samples) with a load step and a 20-sample watchdog: short enough for many runs in CI.
extern const char* const kChaosBaseScenario;

}  // namespace doblab
