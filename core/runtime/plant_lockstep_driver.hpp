// PlantLockstepDriver: the plant's lockstep loop (docs/design.md §3) over its ports, without DDS.
// Per sample k:
//   1. progress k; the fault gate holds simulated time while process faults are due at k
//      (false: the launcher is gone → `error` event, exit 4);
//   2. begin_sample(); state k goes out if the model says so (kept for resends);
//   3. while the engine awaits a command: every arrived command is offered; the controller lost
//      (DDS says so) → engine.peer_lost() and one pace of max(T_s, 1 ms) wall time; otherwise a
//      wait for the next command of at most b, b = 2, 4, 8, … ms capped at 50 ms; after each
//      timeout the awaited state is resent (best-effort QoS or hot standby; the controller answers
//      it again, idempotent). A live controller is never given up on, however slow;
//   4. end_interval() → telemetry k; advance().
// run() returns 0 at the end of the run (or divergence), 130 on a stop request, 4 as above.
#pragma once

#include <cstdint>

#include "core/base/recent_window.hpp"
#include "core/runtime/controller_watch.hpp"
#include "core/runtime/plant_engine.hpp"
#include "core/runtime/plant_ports.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::runtime {

class PlantLockstepDriver {
 public:
  static constexpr std::int64_t kFirstBackoffNs = 2'000'000, kMaxBackoffNs = 50'000'000;

  PlantLockstepDriver(const Scenario& s, PlantEngine& e, PlantPorts& p, Inbox<CommandMsg>& commands, FaultGate& faults);
  int run();
  std::int64_t states_resent() const { return states_resent_; }

 private:
  void await_commands();
  void drain();

  PlantEngine& e_;
  PlantPorts& p_;
  Inbox<CommandMsg>& commands_;
  FaultGate& faults_;
  ControllerWatch watch_;
  const bool resend_;
  const std::int64_t lost_pace_ns_;
  RecentWindow<StateMsg> recent_;  // the states sent, for resends
  std::int64_t states_resent_ = 0;
};

}  // namespace doblab::runtime
