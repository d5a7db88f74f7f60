// Bounded single-producer / single-consumer ring: the hand-off between a realtime loop and
// another thread without a lock or an allocation (as realtime_tools' RealtimeBuffer does).
// Indices only grow; slot = index mod capacity. The producer publishes a slot with a release
// store of tail, the consumer frees it with a release store of head.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>

namespace doblab {

template <class T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity) : capacity_(capacity), slots_(new T[capacity]) {}

  // Producer: false (nothing written) when the ring is full.
  bool push(const T& v) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) >= capacity_) return false;
    slots_[tail % capacity_] = v;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer: hands every queued element to f (in push order) and frees them; returns the count.
  template <class F>
  std::size_t drain(F&& f) {
    std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t n = tail - head;
    for (; head != tail; ++head) f(slots_[head % capacity_]);
    head_.store(head, std::memory_order_release);
    return n;
  }

  std::size_t capacity() const { return capacity_; }

 private:
  const std::size_t capacity_;
  std::unique_ptr<T[]> slots_;
  std::atomic<std::size_t> head_{0};
  std::atomic<std::size_t> tail_{0};
};

}  // namespace doblab
