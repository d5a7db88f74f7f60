#include <gtest/gtest.h>

#include <fstream>

#include "core/scenario/config.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/scenario/session.hpp"
#include "core/runtime/simulator.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

// scenario.resolved.yaml loads back to the same scenario (same canonical text) for every
// reference type, and `simulate` of it gives the same trajectory.
TEST(RunIdentity, ResolvedYamlLoadsBackToTheSameScenario) {
  for (const std::string ref : {"{type: step, amplitude: 1.0, time: 0.01}", "{type: smooth_step, duration: 0.05}",
                                "{type: sine, amplitude: 0.5, frequency: 2.0}",
                                "{type: chirp, f0: 1.0, f1: 20.0, duration: 0.1}"}) {
    const Scenario a = test::paper_scenario("fig6_regulation.yaml", {"controller.reference=" + ref, "duration=0.05"});
    test::TempDir dir;
    write_run_identity(dir.str(), a, "00000000000000ab", runtime::digest_of(runtime::canonical_text(a)));
    const Scenario b = load_scenario(dir.str() + "/scenario.resolved.yaml", {});
    EXPECT_EQ(runtime::canonical_text(a), runtime::canonical_text(b)) << ref;
    const auto ra = simulate(a), rb = simulate(b);
    ASSERT_EQ(ra.samples.size(), rb.samples.size());
    EXPECT_EQ(ra.samples.back().plant.q, rb.samples.back().plant.q) << ref;
    const std::string run = test::read_text(dir.str() + "/run.json");
    EXPECT_NE(run.find("\"run_id\": \"00000000000000ab\""), std::string::npos) << run;
  }
}

// `simulate` models the loop in simulated time in either mode: a realtime scenario simulates
// like its lockstep twin (the commands are applied).
TEST(RunIdentity, SimulateOfARealtimeScenarioAppliesTheCommands) {
  const Scenario rt = test::paper_scenario("fig6_regulation.yaml", {"mode=realtime", "duration=0.2"});
  const Scenario ls = test::paper_scenario("fig6_regulation.yaml", {"duration=0.2"});
  const auto a = simulate(rt), b = simulate(ls);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(a.samples.back().plant.q, b.samples.back().plant.q);
  EXPECT_GT(a.samples.back().plant.q, 0.5);  // the step was followed (before the fix: q stayed 0)
}
