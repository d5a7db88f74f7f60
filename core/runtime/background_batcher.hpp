// Per-sample records leave the loop thread here: the loop push()es each record into a lock-free
// ring (no allocation, no lock shared with DDS); a background thread at normal priority groups
// them `batch` at a time and hands each group to `publish` (the node's DDS write). The loop
// never serialises or sends a record itself. Records are never dropped: a full ring makes
// push() wait for the thread and counts a stall (the ring holds seconds of records).
#pragma once

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "core/base/thread_name.hpp"
#include "core/base/spsc_ring.hpp"
#include "core/runtime/ports.hpp"

namespace doblab::runtime {

template <class Record>
class BackgroundBatcher : public RecordSink<Record> {
 public:
  using Publish = std::function<void(const std::vector<Record>&)>;

  BackgroundBatcher(int batch, Publish publish, std::size_t capacity = 1 << 14)
      : batch_(static_cast<std::size_t>(batch < 1 ? 1 : batch)), publish_(std::move(publish)), ring_(capacity) {
    group_.reserve(batch_);
    thread_ = std::thread([this] {
      name_this_thread("doblab.record");
      run();
    });
  }
  ~BackgroundBatcher() override { stop(); }
  BackgroundBatcher(const BackgroundBatcher&) = delete;
  BackgroundBatcher& operator=(const BackgroundBatcher&) = delete;

  // Producer (one thread at a time).
  void push(const Record& r) override {
    if (!ring_.push(r)) {
      stalls_.fetch_add(1, std::memory_order_relaxed);
      while (!ring_.push(r)) {
        wake();
        std::this_thread::yield();
      }
    }
    ++pushed_;
    if (++since_wake_ >= batch_) wake();  // a full group: the thread sleeps until then
  }

  // Returns when every record pushed so far has been published (a partial group included), or
  // after `timeout`; false then. Called by the producer.
  bool flush(std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (published_.load(std::memory_order_acquire) < pushed_) {
      flush_requested_.store(true, std::memory_order_release);
      wake();
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return true;
  }

  // Publishes what is left and ends the thread.
  void stop() {
    if (!thread_.joinable()) return;
    stop_.store(true, std::memory_order_release);
    wake();
    thread_.join();
  }

  std::int64_t published() const { return published_.load(std::memory_order_acquire); }
  std::int64_t stalls() const { return stalls_.load(std::memory_order_relaxed); }

 private:
  void run() {
    // Realtime nodes create threads under SCHED_FIFO; this one must not compete with the loop.
    sched_param normal{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    while (true) {
      const std::uint32_t seen = signal_.load(std::memory_order_acquire);
      const bool stopping = stop_.load(std::memory_order_acquire);
      const std::size_t n = ring_.drain([this](const Record& r) {
        group_.push_back(r);
        if (group_.size() >= batch_) send();
      });
      // A flush request or the end sends the partial group too, after the drain above.
      if (flush_requested_.exchange(false, std::memory_order_acq_rel) || stopping) send();
      if (stopping) return;
      // No polling: sleeps until the producer signals (a full group, a flush, the end), which
      // costs the loop a futex wake per group, not the thread a wake-up per millisecond.
      if (n == 0) signal_.wait(seen, std::memory_order_acquire);
    }
  }
  void wake() {
    since_wake_ = 0;
    signal_.fetch_add(1, std::memory_order_release);
    signal_.notify_one();
  }
  void send() {
    if (group_.empty()) return;
    publish_(group_);
    published_.fetch_add(static_cast<std::int64_t>(group_.size()), std::memory_order_release);
    group_.clear();
  }

  const std::size_t batch_;
  Publish publish_;
  SpscRing<Record> ring_;
  std::vector<Record> group_;  // the thread's
  std::int64_t pushed_ = 0;    // the producer's
  std::size_t since_wake_ = 0;  // the producer's: records pushed since the last signal
  std::atomic<std::uint32_t> signal_{0};
  std::atomic<std::int64_t> published_{0};
  std::atomic<std::int64_t> stalls_{0};
  std::atomic<bool> flush_requested_{false};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace doblab::runtime
