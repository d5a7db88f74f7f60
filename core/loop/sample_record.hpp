// One sample of a run as simulate and the monitor record it (docs/design.md §6): the plant's
// record, the controller's output it applied, and whether the state and the command got through;
// and a whole run's samples with its divergence and loss counts. The rows of trajectory.csv are
// made from it (core/rundir/run_output.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/loop/controller.hpp"
#include "core/loop/plant_loop.hpp"

namespace doblab {

struct SampleRecord {
  PlantRecord plant;
  ControllerOutput controller;  // of the last state the controller received (held when lost)
  bool state_delivered = true;
  bool command_delivered = true;
};

struct SimulationResult {
  std::vector<SampleRecord> samples;
  bool diverged = false;
  std::optional<double> t_diverge;
  std::int64_t states_lost = 0;
  std::int64_t commands_lost = 0;
};

}  // namespace doblab
