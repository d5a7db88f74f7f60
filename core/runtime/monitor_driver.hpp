// MonitorDriver: the monitor's receive-and-record loop (docs/design.md §3, §6) over its ports,
// without DDS. Each pass waits ≤ 20 ms for telemetry, then hands every record batch and event
// that arrived to the recording (one MonitorEngine, or a robot's: robot_monitor.hpp) with its
// writer's trust verdict (telemetry: the session's plants; status: its controllers; events: the
// writer's role plant / controller / launcher, "" = foreign), logs each new event other than end
// and mode, lets the recording join and write rows and calls the node's pass() (file flush,
// session picker); every 500 ms a status line and the node's status_tick(). run() ends
//   when the plant has ended, every sample is settled and the controller's end record came;
//   5 s after the plant's end (stragglers); on a stop request at the plant's end or 2 s later:
//   → 0 if the plant's end came, else 1;
//   with 1 when no row was written for 30 s before any end of the run.
#pragma once

#include <cstdint>
#include <ostream>
#include <vector>

#include "core/runtime/monitor_engine.hpp"
#include "core/runtime/ports.hpp"

namespace doblab::runtime {

// One message of a record topic: a group of per-sample records.
template <class Record>
struct RecordBatch {
  std::uint32_t axis = kAxis;
  std::vector<Record> records;
};

// What the node does besides recording: after each pass, and every status period.
class MonitorTicks {
 public:
  virtual ~MonitorTicks() = default;
  virtual void pass() = 0;
  virtual void status_tick() = 0;
};

struct MonitorPorts {
  Clock& clock;
  Inbox<RecordBatch<TelemetryRecord>>& telemetry;  // doblab/telemetry
  Inbox<RecordBatch<ControllerRecord>>& status;    // doblab/controller_status
  Inbox<EventRecord>& events;                      // doblab/event
  PeerTrust& plants;
  PeerTrust& controllers;
  PeerTrust& launchers;
  MonitorTicks& ticks;
  std::ostream& log;
};

class MonitorDriver {
 public:
  static constexpr std::int64_t kPassNs = 20'000'000, kStatusNs = 500'000'000, kStragglersNs = 5'000'000'000LL,
                                kStopGraceNs = 2'000'000'000LL, kSilenceNs = 30'000'000'000LL;

  MonitorDriver(Recording& e, MonitorPorts& p) : e_(e), p_(p) {}
  int run();

 private:
  void drain();
  void print_status();

  Recording& e_;
  MonitorPorts& p_;
  Arrival<RecordBatch<TelemetryRecord>> telemetry_;
  Arrival<RecordBatch<ControllerRecord>> status_;
  Arrival<EventRecord> event_;
  std::int64_t last_status_k_ = -1;
};

}  // namespace doblab::runtime
