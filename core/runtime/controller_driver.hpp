// ControllerDriver: the controller node's state path and main loop (docs/design.md §3) over its
// ports, without DDS. Two paths for a state sample:
//   direct  (lockstep; realtime without a state-path impairment): on_state() in the DDS receive
//           thread steps the engine and answers at once;
//   delayed (realtime with an injected state delay or loss): the receive thread only stamps the
//           arrival a (BatchInbox); run() admits it to the state-path DelayLine and hands it to
//           the engine at a + drawn delay, in release order.
// An answer goes out as a command; a fresh answer also as a status record and (warm restart in
// the timeline) a checkpoint. run() lasts until the plant's end (or a stop: 130); the session's
// plant gone (DDS) for more than 5 s ends it with 1. One lock serialises the state path (the
// receive thread) with the main thread; it is never held while waiting.
#pragma once

#include <cstdint>
#include <mutex>
#include <ostream>
#include <vector>

#include "core/loop/controller_checkpoint.hpp"
#include "core/loop/delay_line.hpp"
#include "core/runtime/controller_engine.hpp"
#include "core/runtime/ports.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::runtime {

// The session's plant as the controller hears it (its doblab/event): ended() takes what arrived
// and is true once the plant's end came; wait() waits up to timeout_ns for an event.
class PlantSignals {
 public:
  virtual ~PlantSignals() = default;
  virtual bool ended() = 0;
  virtual void wait(std::int64_t timeout_ns) = 0;
};

struct ControllerPorts {
  Clock& clock;
  Outbox<CommandMsg>& commands;                 // doblab/command
  RecordSink<ControllerRecord>& status;         // doblab/controller_status (batched)
  Outbox<ControllerCheckpoint>* checkpoints;    // doblab/checkpoint; null: no warm restart
  PeerTrust& plants;                            // the session's plants
  PlantSignals& plant;
  BatchInbox<StateMsg>& delayed_states;         // the delayed path's arrivals
  std::ostream& log;
};

class ControllerDriver {
 public:
  static constexpr std::int64_t kPlantLostLimitNs = 5'000'000'000LL, kPassNs = 20'000'000, kPollNs = 200'000;

  ControllerDriver(const Scenario& s, ControllerEngine& e, ControllerPorts& p);
  bool delayed() const { return delayed_; }
  // Direct path, from the receive thread: a state that arrived at arrival_ns from `writer`.
  void on_state(const StateMsg& st, const WriterId& writer, std::int64_t arrival_ns);
  int run();
  // Runs f under the state path's lock (e.g. a flush of the status sink, whose producer it is).
  template <class F>
  void exclusive(F&& f) {
    std::lock_guard<std::mutex> lock(m_);
    f();
  }

 private:
  struct Received {
    StateMsg st;
    bool trusted = false;
  };
  void handle(const StateMsg& st, bool trusted, std::int64_t arrival_ns);  // under m_
  void release_due(std::int64_t until_ns, bool flush = false);
  bool plants_alive();

  ControllerEngine& e_;
  ControllerPorts& p_;
  DelayLine<Received> line_;
  const bool delayed_;
  std::vector<Arrival<StateMsg>> batch_;
  DelayLine<Received>::Held held_;
  std::mutex m_;
};

}  // namespace doblab::runtime
