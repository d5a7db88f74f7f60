// Where a process's threads spend a stretch of wall time: a snapshot of every thread of the
// process (Linux /proc/self/task) at the start of a node's loop and one at its end; their
// difference is the profile of `doblab run --profile` (docs/performance.md).
//
// Per thread, over the window of wall time W:
//   on CPU        = Δ schedstat run time            (ns, the scheduler's own accounting)
//   user / kernel = on CPU split by Δ utime : Δ stime of /proc stat (clock ticks, 10 ms: the
//                   split is coarse, the sum is exact; null when the thread ran less than a tick)
//   runnable      = Δ schedstat run-queue wait       (ready to run, no CPU given)
//   asleep        = W − on CPU − runnable            (blocked: a sleep, a futex, a socket)
//   switches      = Δ voluntary / involuntary context switches of /proc status
// A thread that started inside the window counts from zero; one that ended inside it is not
// seen (the profile says how many threads the window started and ended with).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace doblab::runtime {

struct ThreadSample {
  int tid = 0;
  std::string name;  // comm: Fast DDS names its threads (dds.udp.7412, dds.ev.1, …)
  std::int64_t run_ns = 0, wait_ns = 0;
  std::int64_t user_ticks = 0, kernel_ticks = 0;
  std::int64_t voluntary = 0, involuntary = 0;
};

struct ThreadSnapshot {
  std::int64_t at_ns = 0;  // CLOCK_MONOTONIC
  std::vector<ThreadSample> threads;
};

// Every thread of this process now; a thread gone while it is read is left out.
ThreadSnapshot snapshot_threads();
// One thread of this process now; nullopt when it is gone.
std::optional<ThreadSample> sample_thread(int tid);
// The calling thread's id (gettid).
int current_tid();

// The profile from `before` to `after` (JSON: wall_s, threads_before, threads_after and per thread
// tid, name, loop, on_cpu_pct, user_pct, kernel_pct, runnable_pct, asleep_pct, voluntary,
// involuntary — the busiest first); `loop_tid` marks the loop's thread (0: none).
nlohmann::json thread_profile(const ThreadSnapshot& before, const ThreadSnapshot& after, int loop_tid);

}  // namespace doblab::runtime
