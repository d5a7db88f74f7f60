#include <gtest/gtest.h>

#include "core/base/recent_window.hpp"

using doblab::RecentWindow;

TEST(RecentWindow, KeepsTheLastNIndices) {
  RecentWindow<double, 4> w;
  EXPECT_EQ(w.find(0), nullptr);
  for (int k = 0; k < 10; ++k) w.put(k, 0.5 * k);
  for (int k = 6; k < 10; ++k) {
    ASSERT_NE(w.find(k), nullptr) << k;
    EXPECT_EQ(*w.find(k), 0.5 * k);
  }
  for (int k = 0; k < 6; ++k) EXPECT_EQ(w.find(k), nullptr) << "k=" << k << " was overwritten";
  EXPECT_EQ(w.find(-1), nullptr);  // never stored, though the empty slots hold k = -1
  w.put(7, 42.0);
  EXPECT_EQ(*w.find(7), 42.0);
}
