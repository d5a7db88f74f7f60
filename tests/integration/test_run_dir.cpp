// doblab run (its launcher) refuses a --out that holds a finished run, naming it, and --force
// clears it first (a lockstep run of 10 samples over Fast DDS, on this test's own domain).
#include <gtest/gtest.h>

#include "tests/integration/run_support.hpp"

using namespace doblab::test;

TEST(RunDirectory, RunRefusesAFinishedRunAndForceClearsIt) {
  TempDir dir;
  const TestDomain domain;
  const std::string out = dir.str() + "/r";
  ASSERT_EQ(doblab_run(kFig5, out, domain.id(), "--set duration=0.01", 120).exit_code, 0);
  const auto again = doblab_run(kFig5, out, domain.id(), "--set duration=0.01", 120);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.output.find(" holds a finished run (doblab run) of "), std::string::npos) << again.output;
  const auto forced = doblab_run(kFig5, out, domain.id(), "--set duration=0.01 --force", 120);
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  expect_nothing_left(domain);
}
