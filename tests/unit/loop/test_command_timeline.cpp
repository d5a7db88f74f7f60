#include <gtest/gtest.h>

#include "core/loop/command_timeline.hpp"

using namespace doblab;

namespace {
void expect_pieces(const std::vector<ZohPiece>& got, const std::vector<ZohPiece>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].offset, want[i].offset) << i;
    EXPECT_EQ(got[i].current, want[i].current) << i;
  }
}
}  // namespace

TEST(CommandTimeline, NoDelayReplacesHeldAtOffsetZero) {
  CommandTimeline t(0.5);
  std::vector<ZohPiece> p;
  t.add_delayed(0, 0.0, 2.0);
  t.pieces(0, p);
  expect_pieces(p, {{0.0, 2.0}});
  EXPECT_EQ(t.held(), 2.0);
  t.pieces(1, p);  // nothing new: hold
  expect_pieces(p, {{0.0, 2.0}});
}

TEST(CommandTimeline, FractionalAndWholeDelaysSplitTheInterval) {
  CommandTimeline t(0.0);
  std::vector<ZohPiece> p;
  t.add_delayed(0, 1.25, 3.0);  // takes effect in interval 1 at 0.25
  t.pieces(0, p);
  expect_pieces(p, {{0.0, 0.0}});
  EXPECT_EQ(t.pending(), 1u);
  t.add_delayed(1, 1.25, 4.0);
  t.pieces(1, p);
  expect_pieces(p, {{0.0, 0.0}, {0.25, 3.0}});
  t.pieces(2, p);
  expect_pieces(p, {{0.0, 3.0}, {0.25, 4.0}});
  EXPECT_EQ(t.held(), 4.0);
  EXPECT_EQ(t.last_applied_k(), 1);
}

TEST(CommandTimeline, SeveralCommandsInOneIntervalInOrder) {
  CommandTimeline t(1.0);
  std::vector<ZohPiece> p;
  t.add_at(5, 10, 0.6, 3.0);
  t.add_at(4, 10, 0.2, 2.0);
  t.pieces(10, p);
  expect_pieces(p, {{0.0, 1.0}, {0.2, 2.0}, {0.6, 3.0}});
  EXPECT_EQ(t.stale_dropped(), 0);
}

TEST(CommandTimeline, StaleCommandIsDroppedAndLateOneAppliesAtZero) {
  CommandTimeline t(0.0);
  std::vector<ZohPiece> p;
  t.add_at(7, 10, 0.1, 7.0);
  t.add_at(6, 10, 0.5, 6.0);  // older k arrives later: stale
  t.pieces(10, p);
  expect_pieces(p, {{0.0, 0.0}, {0.1, 7.0}});
  EXPECT_EQ(t.stale_dropped(), 1);
  EXPECT_EQ(t.held(), 7.0);
  t.add_at(8, 9, 0.7, 8.0);  // due in an interval already integrated: at offset 0 of the next
  t.pieces(11, p);
  expect_pieces(p, {{0.0, 8.0}});
  t.add_at(3, 12, 0.0, 3.0);  // stale again
  t.pieces(12, p);
  expect_pieces(p, {{0.0, 8.0}});
  EXPECT_EQ(t.stale_dropped(), 2);
}
