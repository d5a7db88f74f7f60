#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "dashboard/bounded_queue.hpp"

using doblab::dashboard::BoundedQueue;

TEST(DashboardBoundedQueue, FifoBoundedNeverBlocks) {
  BoundedQueue<int> q(5);
  EXPECT_EQ(q.capacity(), 8u);  // rounded up to a power of two
  EXPECT_FALSE(q.try_pop());
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(q.try_push(i));
  EXPECT_FALSE(q.try_push(99));  // full: refused at once
  for (int i = 0; i < 3; ++i) EXPECT_EQ(*q.try_pop(), i);
  for (int i = 8; i < 11; ++i) EXPECT_TRUE(q.try_push(i));  // wraps around
  for (int i = 3; i < 11; ++i) EXPECT_EQ(*q.try_pop(), i);
  EXPECT_FALSE(q.try_pop());
}

TEST(DashboardBoundedQueue, MovesNonTrivialValues) {
  BoundedQueue<std::string> q(2);
  EXPECT_TRUE(q.try_push(std::string(1000, 'x')));
  EXPECT_EQ(q.try_pop()->size(), 1000u);
}

// Four producers (retrying while the ring is full) and one consumer: every value is popped
// exactly once, and each producer's values come out in its order.
TEST(DashboardBoundedQueue, ManyProducersEveryValueOnceInOrder) {
  constexpr int kProducers = 4, kPerProducer = 50000;
  BoundedQueue<std::uint64_t> q(1024);
  std::atomic<int> done{0};
  std::vector<std::int64_t> refused(kProducers, 0);
  std::vector<std::thread> producers;
  for (int p = 0; p < kProducers; ++p) {
    producers.emplace_back([&, p] {
      for (int i = 0; i < kPerProducer; ++i) {
        while (!q.try_push((static_cast<std::uint64_t>(p) << 32) | static_cast<std::uint64_t>(i))) {
          ++refused[p];
          std::this_thread::yield();
        }
      }
      ++done;
    });
  }
  std::vector<std::int64_t> last(kProducers, -1), received(kProducers, 0);
  bool ordered = true;
  for (;;) {
    auto v = q.try_pop();
    if (!v) {
      if (done.load() < kProducers) continue;
      v = q.try_pop();  // every push has returned: empty now means empty for good
      if (!v) break;
    }
    const int p = static_cast<int>(*v >> 32);
    const auto i = static_cast<std::int64_t>(*v & 0xffffffffu);
    ordered &= i > last[p];
    last[p] = i;
    ++received[p];
  }
  for (auto& t : producers) t.join();
  EXPECT_TRUE(ordered);
  for (int p = 0; p < kProducers; ++p) EXPECT_EQ(received[p], kPerProducer) << p;
}
