// The doblab binary: analyze/design options, exit codes and messages.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/unit/test_support.hpp"

namespace {

// `doblab ARGS` (fixed arguments only, no user text: a shell line is fine here).
doblab::test::CommandResult run(const std::string& args) {
  return doblab::test::run_command(doblab::test::doblab_bin() + " " + args);
}

using doblab::test::kFig5;

}  // namespace

// A limit of the analysis alone (README: what analyze handles) names where the value was written.
TEST(AnalysisCli, AnalysisLimitsNameTheFileLineOrTheSet) {
  // Fig. 6 (T_s = 0.1 ms): the loader takes K_P up to 1e14, the analysis up to 1e12.
  const std::string fig6 = doblab::test::paper("fig6_regulation.yaml");
  auto r = run("analyze " + fig6 + " --set controller.pd.kp=1e13");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--set controller.pd.kp=1e13: controller.pd.kp = 1e+13: must be finite, |v| <= 1e12"),
            std::string::npos) << r.output;
  doblab::test::TempDir d;
  std::string text = doblab::test::read_text(fig6);
  const std::size_t at = text.find("kp: ");
  ASSERT_NE(at, std::string::npos);
  const std::size_t end = text.find_first_of(",}\n", at);
  text.replace(at, end - at, "kp: 1.0e13");
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  std::ofstream(d.str() + "/big_kp.yaml") << text;
  r = run("analyze " + d.str() + "/big_kp.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("big_kp.yaml:" + std::to_string(line) + ": controller.pd.kp = 1e+13"), std::string::npos)
      << r.output;
}

TEST(AnalysisCli, BadOptionsExitTwoWithAMessage) {
  auto r = run("analyze " + kFig5 + " --gamma-s 1.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--gamma-s must be in (0, 1)"), std::string::npos) << r.output;
  r = run("analyze " + kFig5 + " --gamma-t 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--gamma-t must be in (0, 1)"), std::string::npos) << r.output;
  r = run("analyze " + kFig5 + " --gamma-s abc");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("expected a number"), std::string::npos) << r.output;
  r = run("analyze " + kFig5 + " --bogus");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown option '--bogus'"), std::string::npos) << r.output;
  r = run("analyze");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing CONFIG"), std::string::npos) << r.output;
  r = run("design --inertia-range 0.001 0.002");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--sample-time TS is required"), std::string::npos) << r.output;
  r = run("design --sample-time 1e-3 --inertia-range 0.004 0.002");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("LO must be <= HI"), std::string::npos) << r.output;
  r = run("design --sample-time 1e-3 --inertia-range 0.001 0.002 --kp 100");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--kp and --kd go together"), std::string::npos) << r.output;
  r = run("design --sample-time -1 --inertia-range 0.001 0.002");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--sample-time must be > 0"), std::string::npos) << r.output;
}

TEST(AnalysisCli, JsonHasTheContractKeys) {
  const auto r = run("analyze " + kFig5 + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  for (const char* k : {"alpha", "x", "inner", "outer", "continuous", "intervals"}) EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"stable", "oscillatory", "pole", "S_peak", "T_peak"}) EXPECT_TRUE(j["inner"].contains(k)) << k;
  for (const char* k : {"poles", "max_pole_modulus", "stable", "S_peak", "S_peak_input", "gain_margin", "phase_margin_deg"})
    EXPECT_TRUE(j["outer"].contains(k)) << k;
  EXPECT_TRUE(j["continuous"]["eq6_holds"].get<bool>());
  EXPECT_NEAR(j["intervals"]["alpha"][0][1].get<double>(), 2.0 / 0.75, 1e-8);
  EXPECT_TRUE(j["continuous"]["intervals"]["alpha"][0][1].is_null());
  EXPECT_EQ(j["outer"]["poles"][0].size(), 2u);
}

TEST(AnalysisCli, BadDesignIsReportedWithExitZero) {
  const auto r = run("analyze " + std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig6_regulation_g22000.yaml");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("inner (DOb) loop unstable"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("continuous-time analysis predicts stability"), std::string::npos) << r.output;
  const auto d = run("design --sample-time 1e-3 --inertia-range 0.002 0.004 --kp 1000 --kd 250 --json");
  EXPECT_EQ(d.exit_code, 0) << d.output;
  EXPECT_TRUE(nlohmann::json::parse(d.output)["feasible"].get<bool>());
}

// design --latency-from: the loop delay a recorded run had (a lockstep run's is its seeded link
// model: 0.21 + 0.37 samples here), in place of the configured one, named in the report.
TEST(AnalysisCli, DesignWithTheLatencyARunMeasured) {
  const std::string dir = ::testing::TempDir() + "doblab-design-latency-" + std::to_string(::getpid());
  const std::string fig5 = std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig5.yaml";
  const auto sim = run("simulate " + fig5 + " --set network.state_delay.fraction=0.21 --set network.command_delay.fraction=0.37 --out " + dir);
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto d = run("design " + fig5 + " --latency-from " + dir + " --json");
  ASSERT_EQ(d.exit_code, 0) << d.output;
  const auto j = nlohmann::json::parse(d.output);
  EXPECT_NEAR(j["delay_samples"].get<double>(), 0.58, 1e-12);
  EXPECT_NE(j["delay_source"].get<std::string>().find(dir), std::string::npos);
  EXPECT_EQ(j["inner_constraint"], "numerical (this loop, delay included)");
  const auto bad = run("design " + fig5 + " --latency-from " + dir + "/nope");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--latency-from"), std::string::npos) << bad.output;
  std::filesystem::remove_all(dir);
}
