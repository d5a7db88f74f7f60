// In-process simulator: the plant loop and the controller stepped in one process with the
// delay/loss model in simulated time. The reference for every distributed lockstep run.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "core/loop/sample_record.hpp"
#include "core/runtime/plant_engine.hpp"
#include "core/runtime/ports.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab {

// `record` = false skips the per-sample records (benchmarks); the summary fields stay valid.
// Events (faults, watchdog, rejections) go to the plant's and the controller's sinks when given. The fault timeline is modelled as the
// nodes execute it: no answers while the controller is crashed or frozen, a fresh controller on
// a cold restart, the same memory on a warm one (its checkpoint is its state at the crash).
SimulationResult simulate(const Scenario& s, bool record = true, runtime::EventSink* plant_events = nullptr,
                          runtime::EventSink* controller_events = nullptr);

// The same run handing each sample to `sink` as it is made (k increasing, the diverged one
// last) instead of keeping it: O(1) memory per sample. The result's `samples` stays empty.
using SampleSink = std::function<void(const SampleRecord&)>;
SimulationResult simulate_streaming(const Scenario& s, const SampleSink& sink, runtime::EventSink* plant_events = nullptr,
                                    runtime::EventSink* controller_events = nullptr);

namespace runtime {
class ControllerEngine;
}  // namespace runtime

// One sample of one axis in process, after the plant's begin_sample(): the state straight to the
// controller engine, its command straight back (the link model's fate applied as the plant node
// does), the interval closed (end_interval). `last` holds the controller's latest output; lost
// states and commands are counted in `r`. simulate and simulate_robot both step through it.
SampleRecord step_in_process(runtime::PlantEngine& plant, runtime::ControllerEngine& controller, ControllerOutput& last,
                             const runtime::PlantEngine::Sample& smp, SimulationResult& r);

}  // namespace doblab
