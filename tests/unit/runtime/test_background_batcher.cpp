#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

#include "core/runtime/background_batcher.hpp"

using doblab::runtime::BackgroundBatcher;

namespace {
struct Groups {
  std::mutex m;
  std::vector<std::vector<int>> got;
  std::thread::id thread;
  void operator()(const std::vector<int>& g) {
    std::lock_guard<std::mutex> lock(m);
    got.push_back(g);
    thread = std::this_thread::get_id();
  }
};
}  // namespace

TEST(BackgroundBatcher, PublishesFullGroupsOnItsOwnThreadAndTheRestAtStop) {
  Groups g;
  BackgroundBatcher<int> b(3, [&g](const std::vector<int>& v) { g(v); }, 8);
  for (int i = 0; i < 7; ++i) b.push(i);
  b.stop();
  ASSERT_EQ(g.got.size(), 3u);
  EXPECT_EQ(g.got[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(g.got[1], (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(g.got[2], (std::vector<int>{6}));  // the partial group at the end
  EXPECT_EQ(b.published(), 7);
  EXPECT_NE(g.thread, std::this_thread::get_id());
}

TEST(BackgroundBatcher, FlushPublishesThePartialGroupAndKeepsRunning) {
  Groups g;
  BackgroundBatcher<int> b(100, [&g](const std::vector<int>& v) { g(v); });
  b.push(1);
  b.push(2);
  ASSERT_TRUE(b.flush());
  EXPECT_EQ(b.published(), 2);
  b.push(3);
  b.stop();
  ASSERT_EQ(g.got.size(), 2u);
  EXPECT_EQ(g.got[0], (std::vector<int>{1, 2}));
  EXPECT_EQ(g.got[1], (std::vector<int>{3}));
}

TEST(BackgroundBatcher, AFullRingStallsTheProducerButLosesNothing) {
  Groups g;
  std::atomic<bool> open{false};  // the publisher blocks on its first group until released
  BackgroundBatcher<int> b(
      2,
      [&](const std::vector<int>& v) {
        while (!open.load()) std::this_thread::yield();
        g(v);
      },
      4);
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    open = true;
  });
  for (int i = 0; i < 40; ++i) b.push(i);
  release.join();
  b.stop();
  EXPECT_GT(b.stalls(), 0);
  std::vector<int> all;
  for (const auto& v : g.got) all.insert(all.end(), v.begin(), v.end());
  ASSERT_EQ(all.size(), 40u);
  for (int i = 0; i < 40; ++i) EXPECT_EQ(all[static_cast<std::size_t>(i)], i);
}
