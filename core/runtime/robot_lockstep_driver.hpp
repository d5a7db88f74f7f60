// RobotLockstepDriver: the plant's lockstep loop for several axes (docs/design.md §12) over its
// ports, without DDS: plant_lockstep_driver.hpp's loop with one state and one awaited command per
// joint. Per sample k:
//   1. progress k; the fault gate holds simulated time while process faults are due at k;
//   2. begin_sample() of every joint; each state k goes out with its axis (kept for resends);
//   3. until no joint awaits a command: every arrived command is offered to the joint its axis
//      names (one outside the robot to joint 0, which rejects it: wrong_axis); no controller of
//      the session alive (DDS says so) → every awaiting joint's peer_lost() and one pace of
//      max(T_s, 1 ms); otherwise a wait for the next command of at most b, b = 2, 4, … ms capped
//      at 50 ms; after each timeout the awaited states are resent (idempotent);
//   4. every joint's end_interval() → its telemetry k; the robot advances (robot_plant.hpp).
// run() returns 0 at the end of the run (or divergence), 130 on a stop request, 4 when the
// launcher executing a process fault is gone.
#pragma once

#include <cstdint>
#include <vector>

#include "core/base/recent_window.hpp"
#include "core/runtime/plant_ports.hpp"
#include "core/runtime/robot_plant.hpp"

namespace doblab::runtime {

struct RobotPlantPorts {
  Clock& clock;
  Outbox<StateMsg>& states;                                 // doblab/state, keyed by axis
  std::vector<RecordSink<TelemetryRecord>*> telemetry;      // per joint: doblab/telemetry of axis i
  PeerTrust& controllers;                                   // the session's controllers
  ProgressSink& progress;
  EventSink& events;                                        // doblab/event (the robot's own)
  std::ostream& log;
};

class RobotLockstepDriver {
 public:
  static constexpr std::int64_t kFirstBackoffNs = 2'000'000, kMaxBackoffNs = 50'000'000;

  RobotLockstepDriver(const Scenario& s, RobotPlant& robot, RobotPlantPorts& p, Inbox<CommandMsg>& commands,
                      FaultGate& faults);
  int run();
  std::int64_t states_resent() const { return states_resent_; }

 private:
  bool awaiting() const;
  void await_commands();
  void drain();
  void resend_awaited();

  RobotPlant& robot_;
  RobotPlantPorts& p_;
  Inbox<CommandMsg>& commands_;
  FaultGate& faults_;
  const std::int64_t lost_pace_ns_;
  std::vector<RecentWindow<StateMsg>> recent_;  // per joint: the states sent, for resends
  std::vector<PlantEngine::Sample> samples_;   // this sample's, per joint
  std::int64_t states_resent_ = 0;
  bool alive_ = true;
};

}  // namespace doblab::runtime
