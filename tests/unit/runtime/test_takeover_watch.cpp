#include <gtest/gtest.h>

#include "core/runtime/takeover_watch.hpp"

using doblab::runtime::TakeoverWatch;

TEST(TakeoverWatch, AChangeOfWriterAfterTheStartIsATakeover) {
  TakeoverWatch<int> w;
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(w.applied_from(1));
  EXPECT_TRUE(w.applied_from(2));   // 10 from writer 1, then writer 2: the standby took over
  EXPECT_FALSE(w.applied_from(2));
  EXPECT_FALSE(w.applied_from(1));  // only 2 from writer 2: not settled, not a takeover
}

TEST(TakeoverWatch, AlternationDuringStartUpIsNotATakeover) {
  TakeoverWatch<int> w;
  for (int i = 0; i < 30; ++i) EXPECT_FALSE(w.applied_from(i % 2)) << i;
  for (int i = 0; i < 9; ++i) EXPECT_FALSE(w.applied_from(7));
  EXPECT_FALSE(w.applied_from(8));  // 9 in a row is still settling
}
