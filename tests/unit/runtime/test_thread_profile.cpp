#include "core/runtime/thread_profile.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <thread>

using doblab::runtime::current_tid;
using doblab::runtime::snapshot_threads;
using doblab::runtime::thread_profile;

namespace {

const nlohmann::json* row_of(const nlohmann::json& p, int tid) {
  for (const auto& r : p["threads"]) {
    if (r["tid"] == tid) return &r;
  }
  return nullptr;
}

}  // namespace

// A thread that spins and one that sleeps through the same window: the spinner is never asleep,
// the sleeper almost always, each row adds up to the window, and a name with ") (" in it is read.
TEST(ThreadProfile, ASpinnerIsOnCpuAndASleeperAsleep) {
  std::atomic<bool> stop{false};
  std::atomic<int> spin_tid{0}, sleep_tid{0};
  std::thread spinner([&] {
    pthread_setname_np(pthread_self(), "spin) (x");
    spin_tid = current_tid();
    while (!stop) {
    }
  });
  std::thread sleeper([&] {
    sleep_tid = current_tid();
    while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  });
  while (spin_tid == 0 || sleep_tid == 0) std::this_thread::yield();
  const auto before = snapshot_threads();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto after = snapshot_threads();
  stop = true;
  spinner.join();
  sleeper.join();

  const nlohmann::json p = thread_profile(before, after, spin_tid);
  ASSERT_GE(p["threads"].size(), 3u);
  const nlohmann::json* spin = row_of(p, spin_tid);
  const nlohmann::json* sleep = row_of(p, sleep_tid);
  ASSERT_NE(spin, nullptr);
  ASSERT_NE(sleep, nullptr);
  EXPECT_EQ((*spin)["name"], "spin) (x");
  EXPECT_TRUE((*spin)["loop"].get<bool>());
  EXPECT_TRUE((*spin)["user_pct"].is_number());  // 300 ms of spinning spans clock ticks
  EXPECT_FALSE((*sleep)["loop"].get<bool>());
  // Spinning is running or waiting for a CPU, never blocked.
  EXPECT_GT((*spin)["on_cpu_pct"].get<double>(), 10.0);
  EXPECT_LT((*spin)["asleep_pct"].get<double>(), 10.0);
  EXPECT_GT((*sleep)["asleep_pct"].get<double>(), 80.0);
  EXPECT_GE((*sleep)["voluntary"].get<long>(), 5);  // ≥ 15 sleeps of 20 ms
  for (const auto* r : {spin, sleep}) {
    const double sum = (*r)["on_cpu_pct"].get<double>() + (*r)["runnable_pct"].get<double>() + (*r)["asleep_pct"].get<double>();
    EXPECT_NEAR(sum, 100.0, 2.0);
    if ((*r)["user_pct"].is_number()) {  // null: it ran less than a clock tick
      EXPECT_NEAR((*r)["user_pct"].get<double>() + (*r)["kernel_pct"].get<double>(), (*r)["on_cpu_pct"].get<double>(), 1e-9);
    }
  }
  EXPECT_NEAR(p["wall_s"].get<double>(), 0.3, 0.3);
  // The busiest first.
  EXPECT_EQ(p["threads"][0]["tid"], spin_tid.load());
}

// A thread that started inside the window counts from zero; its own figures are the window's.
TEST(ThreadProfile, AThreadStartedInsideTheWindowCountsFromZero) {
  const auto before = snapshot_threads();
  std::atomic<bool> stop{false};
  std::atomic<int> tid{0};
  std::thread t([&] {
    tid = current_tid();
    while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  });
  while (tid == 0) std::this_thread::yield();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto after = snapshot_threads();
  stop = true;
  t.join();
  const nlohmann::json p = thread_profile(before, after, 0);
  EXPECT_EQ(p["threads_after"].get<std::size_t>(), p["threads_before"].get<std::size_t>() + 1);
  const nlohmann::json* r = row_of(p, tid);
  ASSERT_NE(r, nullptr);
  EXPECT_GE((*r)["voluntary"].get<long>(), 5);
  EXPECT_LT((*r)["voluntary"].get<long>(), 1000);  // its own switches, not a difference with another thread's
}
