#include <gtest/gtest.h>

#include "core/runtime/watchdog.hpp"

using doblab::runtime::Watchdog;

TEST(Watchdog, TripsAfterLimitMissingIntervalsAndRecoversOnTheFirstValidOne) {
  Watchdog w(3);
  EXPECT_EQ(w.update(false), Watchdog::Change::none);
  EXPECT_EQ(w.update(false), Watchdog::Change::none);
  EXPECT_FALSE(w.tripped());
  EXPECT_EQ(w.update(false), Watchdog::Change::tripped);  // the 3rd missing interval
  EXPECT_TRUE(w.tripped());
  EXPECT_EQ(w.update(false), Watchdog::Change::none);  // trips once
  EXPECT_EQ(w.missing(), 4);
  EXPECT_EQ(w.update(true), Watchdog::Change::recovered);
  EXPECT_FALSE(w.tripped());
  EXPECT_EQ(w.missing(), 0);
  EXPECT_EQ(w.update(false), Watchdog::Change::none);
  EXPECT_EQ(w.update(true), Watchdog::Change::none);  // 1 missing < limit: nothing to recover
  EXPECT_EQ(w.trips(), 1);
  EXPECT_EQ(w.recoveries(), 1);
}
