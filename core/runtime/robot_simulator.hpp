// In-process simulator of several axes (docs/design.md §12): the robot plant (robot_plant.hpp:
// one plant engine per joint) and one controller engine per joint (the single-axis engine, on its joint's
// scenario, axis_scenario), stepped sample by sample in axis order. The joints of an
// `independent` robot each integrate their own exact servo; the two joints of a `planar_2r` arm
// integrate together (core/loop/arm_plant.hpp). A run ends for all axes when one diverges.
// Each joint's events carry "axis": i in their detail.
#pragma once

#include <functional>
#include <vector>

#include "core/loop/sample_record.hpp"
#include "core/runtime/ports.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab {

struct RobotSimulation {
  std::vector<SimulationResult> axes;  // per joint: diverged, lost counts (samples empty)
  bool diverged = false;
  std::optional<double> t_diverge;
};

// Each sample of each joint as it is made: k increasing, axes in order within a k.
using AxisSampleSink = std::function<void(std::size_t axis, const SampleRecord&)>;
RobotSimulation simulate_robot(const Scenario& s, const AxisSampleSink& sink, runtime::EventSink* plant_events = nullptr,
                               runtime::EventSink* controller_events = nullptr);

}  // namespace doblab
