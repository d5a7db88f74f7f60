#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "core/base/spsc_ring.hpp"

using doblab::SpscRing;

TEST(SpscRing, KeepsOrderAndRefusesWhenFull) {
  SpscRing<int> r(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.push(i));
  EXPECT_FALSE(r.push(99));  // full: nothing written
  std::vector<int> got;
  EXPECT_EQ(r.drain([&](int v) { got.push_back(v); }), 4u);
  EXPECT_EQ(got, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(r.push(4));  // the slots are free again and the index wraps
  got.clear();
  r.drain([&](int v) { got.push_back(v); });
  EXPECT_EQ(got, (std::vector<int>{4}));
}

TEST(SpscRing, TwoThreadsLoseAndDuplicateNothing) {
  SpscRing<long> r(64);
  constexpr long kN = 200000;
  std::thread producer([&] {
    for (long i = 0; i < kN; ++i) {
      while (!r.push(i)) std::this_thread::yield();
    }
  });
  long expected = 0, bad = 0;
  while (expected < kN) {
    r.drain([&](long v) {
      if (v != expected) ++bad;
      expected = v + 1;
    });
  }
  producer.join();
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(expected, kN);
}
