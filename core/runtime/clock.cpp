#include "core/runtime/clock.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace doblab::transport {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = deadline_ns / 1000000000LL;
  ts.tv_nsec = deadline_ns % 1000000000LL;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

SchedulingResult setup_realtime_scheduling(bool try_fifo, int priority) {
  SchedulingResult r;
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  r.timer_slack_ns = prctl(PR_GET_TIMERSLACK, 0UL, 0UL, 0UL, 0UL);
  r.policy = "SCHED_OTHER";
  if (!try_fifo) return r;
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    r.policy = "SCHED_FIFO";
    r.priority = priority;
  } else {
    r.warning = std::string("SCHED_FIFO not permitted (") + std::strerror(errno) +
                "); running SCHED_OTHER with 1 ns timer slack";
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) r.memory_locked = true;
  return r;
}

}  // namespace doblab::transport
