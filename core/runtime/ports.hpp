// The engines' small port interfaces and the plain samples that cross them (docs/design.md §1): the
// engines know nothing of DDS; a node adapts these to typed topics, `simulate` to function calls.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace doblab::runtime {

inline constexpr std::uint32_t kAxis = 0;

// Telemetry flags (PlantSample.flags on the wire).
inline constexpr std::uint8_t kFlagDeadlineMiss = 1, kFlagWatchdog = 2, kFlagLate = 4, kFlagPeerLost = 8;
// Controller status flags (ControllerSample.flags).
inline constexpr std::uint8_t kFlagOverrun = 1, kFlagMissed = 2, kFlagResend = 4;

struct StateMsg {
  std::uint32_t axis = kAxis;
  std::int64_t k = 0;
  double t_k = 0.0;
  double q = 0.0;
  double v = 0.0;
  std::int64_t stamp_ns = 0;
};

struct CommandMsg {
  std::uint32_t axis = kAxis;
  std::int64_t k = 0;  // the state answered
  double current = 0.0;
  std::int64_t state_stamp_ns = 0;
  std::int64_t stamp_ns = 0;
};

// Events (faults, watchdog, rejections, end records) go out through a sink: DDS in a node,
// a file or nothing in `simulate`. `detail` is a small JSON object.
class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void event(const std::string& kind, std::int64_t k, const std::string& detail) = 0;
};

class NullEventSink : public EventSink {
 public:
  void event(const std::string&, std::int64_t, const std::string&) override {}
};

// ---- the ports of the node drivers (plant_*_driver.hpp, controller_driver.hpp, monitor_driver.hpp) ----

// Who wrote a sample: the writer's participant (its DDS GUID prefix in a node).
using WriterId = std::array<unsigned char, 12>;

// Time and the stop request: CLOCK_MONOTONIC and SIGINT/SIGTERM in a node, a fake in the tests.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() = 0;
  virtual void sleep_until_ns(std::int64_t deadline_ns) = 0;
  // Busy-waits on the clock to the deadline (the last few µs before a realtime deadline); a clock
  // that only jumps (a test's) sleeps.
  virtual void spin_until_ns(std::int64_t deadline_ns) { sleep_until_ns(deadline_ns); }
  virtual bool stop_requested() = 0;
  // A realtime period's wake-up: sleep until `spin_ns` before the deadline, spin on the clock to
  // it (realtime.spin_us), and return the time woken.
  std::int64_t wake_at(std::int64_t deadline_ns, std::int64_t spin_ns) {
    sleep_until_ns(deadline_ns - spin_ns);
    if (spin_ns > 0) spin_until_ns(deadline_ns);
    return now_ns();
  }
};

// The session's members of one role (docs/design.md §3): whose samples count, and whether any lives.
class PeerTrust {
 public:
  virtual ~PeerTrust() = default;
  virtual bool trusted(const WriterId& writer) = 0;
  virtual bool any_alive() = 0;
};

// A sample as it arrived: when (CLOCK_MONOTONIC ns) and from which writer.
template <class Msg>
struct Arrival {
  Msg sample{};
  std::int64_t at_ns = 0;
  WriterId writer{};
};

// Samples that arrived for a lockstep loop, one at a time (the DDS reader's queue in a node).
template <class Msg>
class Inbox {
 public:
  virtual ~Inbox() = default;
  virtual bool take(Arrival<Msg>& out) = 0;
  // Waits up to timeout_ns for something new; false on timeout.
  virtual bool wait(std::int64_t timeout_ns) = 0;
};

// Samples that arrived for a periodic loop, collected once per period: the DDS side stamps each
// in its receive thread and hands it over lock-free. take_all() replaces `out` with everything
// since the last call; `out` keeps its capacity, so there is no allocation per period.
template <class Msg>
class BatchInbox {
 public:
  virtual ~BatchInbox() = default;
  virtual void take_all(std::vector<Arrival<Msg>>& out) = 0;
};

// A loop sample leaves (doblab/state, doblab/command).
template <class Msg>
class Outbox {
 public:
  virtual ~Outbox() = default;
  virtual void publish(const Msg& m) = 0;
};

// Per-sample records leave (doblab/telemetry, doblab/controller_status): push() must not block
// the loop (the node batches them on a background thread).
template <class Record>
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void push(const Record& r) = 0;
};

}  // namespace doblab::runtime
