#include <gtest/gtest.h>

#include "core/loop/plant_loop.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

TEST(PlantLoop, FractionalDelayPiecesAndAwaitedCommand) {
  const Scenario s = test::paper_scenario("fig5.yaml", {"network.command_delay.samples=1",
                                                        "network.command_delay.fraction=0.5"});
  PlantLoop loop(s);
  loop.sample();
  EXPECT_EQ(loop.fate().loop_delay_samples, 1.5);
  EXPECT_EQ(loop.awaited_command(), 0);  // taken in within sample 0, though due in interval 1
  EXPECT_EQ(loop.command(0, 4.0), CommandOutcome::applied);
  EXPECT_FALSE(loop.awaited_command().has_value());
  EXPECT_NE(loop.command(0, 4.0), CommandOutcome::applied);  // already received
  EXPECT_NE(loop.command(9, 1.0), CommandOutcome::applied);  // never sent
  loop.advance();
  ASSERT_EQ(loop.last_pieces().size(), 1u);
  loop.sample();
  loop.fate();
  EXPECT_EQ(loop.awaited_command(), 1);  // command 1 is due in interval 2
  loop.command(1, 5.0);
  loop.advance();  // interval 1: 0 until T/2, then command 0
  ASSERT_EQ(loop.last_pieces().size(), 2u);
  EXPECT_EQ(loop.last_pieces()[1].offset, 0.5);
  EXPECT_EQ(loop.last_pieces()[1].current, 4.0);
  // Exact: q(2T) = ½·a·(T/2)² with a = K_τ·4/J_m.
  const double a = 0.25 * 4.0 / 0.003, h = 0.5e-3;
  EXPECT_NEAR(loop.state().q, 0.5 * a * h * h, 1e-18);
  loop.safe_state();
  loop.sample();
  EXPECT_EQ(loop.record().current_applied, 0.0);
}
