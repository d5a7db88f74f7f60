// What the plant drivers (plant_lockstep_driver.hpp, plant_realtime_driver.hpp) need from the
// world, as ports (ports.hpp): the plant node implements them over DDS, the unit tests in process.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>

#include "core/runtime/plant_engine.hpp"
#include "core/runtime/ports.hpp"

namespace doblab::runtime {

// The session's progress: the sample k the loop is at (the node announces it off the loop thread).
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  virtual void set_k(std::int64_t k) = 0;
};

// Process faults in lockstep (docs/design.md §8): simulated time holds at sample k while a step of
// the fault timeline is due there and the launcher executes it; false: the launcher is gone
// (or a stop came), the run cannot go on deterministically.
class FaultGate {
 public:
  virtual ~FaultGate() = default;
  virtual bool hold_at(std::int64_t k) = 0;
};

// The gate at sample k (t s): nullopt to go on; else the run's exit code — 130 on a stop request,
// 4 when the launcher executing the fault timeline is gone (said on `log` and as an `error` event).
std::optional<int> fault_gate_exit(FaultGate& gate, Clock& clock, std::ostream& log, EventSink& events, std::int64_t k,
                                   double t);

struct PlantPorts {
  Clock& clock;
  Outbox<StateMsg>& states;                // doblab/state
  RecordSink<TelemetryRecord>& telemetry;  // doblab/telemetry, batched off the loop thread
  PeerTrust& controllers;                  // the session's controllers
  ProgressSink& progress;
  EventSink& events;                       // doblab/event
  std::ostream& log;                       // a line per notable change (stderr in the node)
};

}  // namespace doblab::runtime
