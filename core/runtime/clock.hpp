// Clocks and periodic scheduling for realtime mode (docs/design.md §3): CLOCK_MONOTONIC absolute
// deadlines with clock_nanosleep(TIMER_ABSTIME); SCHED_FIFO + mlockall when permitted, otherwise
// SCHED_OTHER with a 1 ns timer slack (and a warning).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "core/runtime/ports.hpp"

namespace doblab::transport {

// Set by SIGINT/SIGTERM (node_main.hpp): the node finishes its current sample, flushes and exits
// (130). Every bounded wait of the transport also ends on it.
inline std::atomic<bool> g_stop_requested{false};

inline bool stop_requested() { return g_stop_requested.load(std::memory_order_relaxed); }

std::int64_t monotonic_ns();
void sleep_until_ns(std::int64_t deadline_ns);

// The drivers' clock port (core/runtime/ports.hpp) in a node.
class MonotonicClock : public runtime::Clock {
 public:
  std::int64_t now_ns() override { return monotonic_ns(); }
  void sleep_until_ns(std::int64_t deadline_ns) override { transport::sleep_until_ns(deadline_ns); }
  void spin_until_ns(std::int64_t deadline_ns) override {
    while (monotonic_ns() < deadline_ns) {  // bounded by the deadline: the clock is monotonic
    }
  }
  bool stop_requested() override { return transport::stop_requested(); }
};

struct SchedulingResult {
  std::string policy;  // "SCHED_FIFO" or "SCHED_OTHER"
  int priority = 0;
  bool memory_locked = false;
  long timer_slack_ns = -1;
  std::string warning;  // non-empty when FIFO was requested but not granted
};

SchedulingResult setup_realtime_scheduling(bool try_fifo, int priority);

}  // namespace doblab::transport
