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

// Files of different runs in one directory are named, with both ids; the dashboard's reader, the
// MCAP export and check refuse such a directory.
TEST(RunIdentity, FilesOfDifferentRunsAreNamed) {
  test::TempDir d;
  const std::string dir = d.str() + "/r";
  ASSERT_EQ(test::run_command(test::doblab_bin() + " simulate " + test::kFig5 + " --set duration=0.02 --out " + dir).exit_code, 0);
  EXPECT_FALSE(mixed_run_files(dir));  // simulate's own files agree
  std::ofstream(dir + "/run.json") << R"({"command":"run","run_id":"00000000000000aa","scenario_digest":"d1"})";
  EXPECT_FALSE(mixed_run_files(dir));  // simulate's summary names no run id
  std::ofstream(dir + "/summary.json") << R"({"run_id":"00000000000000bb","scenario":{"sample_time":0.001}})";
  const auto mixed = mixed_run_files(dir);
  ASSERT_TRUE(mixed);
  EXPECT_EQ(*mixed, dir + ": summary.json is of run_id 00000000000000bb, run.json of 00000000000000aa: files of different runs");
  std::ofstream(dir + "/summary.json") << R"({"run_id":"00000000000000aa"})";
  std::ofstream(dir + "/events.jsonl") << R"({"detail":{"mode":"lockstep","run_id":"00000000000000cc"},"k":0,"kind":"mode"})" << "\n";
  ASSERT_TRUE(mixed_run_files(dir));
  EXPECT_NE(mixed_run_files(dir)->find("events.jsonl is of run_id 00000000000000cc"), std::string::npos);
  const auto plot = test::run_command(test::doblab_bin() + " plot " + dir + " --out " + d.str() + "/x.png");
  EXPECT_EQ(plot.exit_code, 2);
  EXPECT_NE(plot.output.find("files of different runs"), std::string::npos) << plot.output;
  const auto mcap = test::run_command(test::doblab_bin() + " export " + dir + " --mcap " + d.str() + "/x.mcap");
  EXPECT_EQ(mcap.exit_code, 2);
  EXPECT_NE(mcap.output.find("files of different runs"), std::string::npos) << mcap.output;
}
