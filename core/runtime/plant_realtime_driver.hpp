// PlantRealtimeDriver: the plant's realtime loop (docs/design.md §3) over its ports, without DDS.
// Period j has the absolute deadline d_j = t0 + j·T_s (t0 = start + 20 ms); per period:
//   sleep until d_j (with realtime.spin_us = σ: until d_j − σ, then spin on the clock to d_j),
//   wake w_j; w_j − d_j > T_s counts an overrun;
//   j > 0: the commands that arrived (stamped a by the receive thread) enter the command-path
//          DelayLine, effective at a + injected delay; those effective before d_j are applied in
//          interval j−1 = [d_{j−1}, d_j) (engine.apply_realtime), then advance();
//   state j goes out stamped d_j; only then the telemetry record of j−1 (bookkeeping never
//   delays the state); period error w_j − d_j, controller presence, progress.
// The loop allocates nothing per period (reserved buffers; DelayLine reserves its heap) and
// takes no lock shared with a DDS thread (the inbox is lock-free towards the loop).
// run() returns 0 at the end of the run (or divergence), 130 on a stop request.
#pragma once

#include <cstdint>
#include <vector>

#include "core/loop/delay_line.hpp"
#include "core/runtime/controller_watch.hpp"
#include "core/runtime/plant_engine.hpp"
#include "core/runtime/plant_ports.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::runtime {

class PlantRealtimeDriver {
 public:
  static constexpr std::int64_t kStartDelayNs = 20'000'000;
  static constexpr std::size_t kBatch = 1024;  // the inbox ring's capacity (transport/arrival_inbox.hpp)

  PlantRealtimeDriver(const Scenario& s, PlantEngine& e, PlantPorts& p, BatchInbox<CommandMsg>& commands);
  int run();

 private:
  void admit_arrivals();

  PlantEngine& e_;
  PlantPorts& p_;
  BatchInbox<CommandMsg>& commands_;
  ControllerWatch watch_;
  const std::int64_t ts_ns_;
  const std::int64_t spin_ns_;
  DelayLine<PlantEngine::Arrival> line_;
  DelayLine<PlantEngine::Arrival>::Held due_;
  std::vector<PlantEngine::Arrival> pending_;
  std::vector<Arrival<CommandMsg>> batch_;
  TelemetryRecord last_record_;
};

}  // namespace doblab::runtime
