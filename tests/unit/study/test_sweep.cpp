// doblab sweep: grid specs, and the observed boundary (simulate, --refine) against the analysis'
// stable α interval of Fig. 5 with and without loop delay.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/unit/test_support.hpp"

#include "core/analysis/analyzer.hpp"
#include "core/analysis/workspace.hpp"
#include "core/study/sweep.hpp"
#include "core/scenario/config.hpp"

using namespace doblab;
using namespace doblab::analysis;
namespace fs = std::filesystem;

namespace {

// `doblab ARGS` (fixed arguments only, no user text: a shell line is fine here).
test::CommandResult doblab_cli(const std::string& args) { return test::run_command(test::doblab_bin() + " " + args); }

using doblab::test::kFig5;

}  // namespace

TEST(AnalysisSweep, GridSpecs) {
  auto g = parse_grid("controller.alpha=0.5:1.5:3");
  EXPECT_EQ(g.key, "controller.alpha");
  ASSERT_EQ(g.values.size(), 3u);
  EXPECT_DOUBLE_EQ(g.values[1], 1.0);
  g = parse_grid("controller.dob.bandwidth=10:1000:3:log");
  EXPECT_TRUE(g.log);
  EXPECT_NEAR(g.values[1], 100.0, 1e-9);
  g = parse_grid("network.command_delay.fraction=0,0.25,0.5");
  EXPECT_EQ(g.values.size(), 3u);
  EXPECT_DOUBLE_EQ(g.values[2], 0.5);
  for (const char* bad : {"alpha", "=1:2:3", "a=1:2", "a=1:2:0", "a=1:2:2.5", "a=0:2:3:log", "a=1,x", "a=1:2:3:lin"})
    EXPECT_THROW(parse_grid(bad), std::invalid_argument) << bad;
  EXPECT_EQ(override_text("controller.alpha", 0.1), "controller.alpha=0.10000000000000001");
  EXPECT_EQ(observation_samples(-1e-3), 14000);
  EXPECT_EQ(observation_samples(0.5), 2000);
  EXPECT_EQ(observation_samples(1e-9), 200000);
}

TEST(AnalysisSweep, BadOptionsExitTwo) {
  // --observe run needs lockstep runs (they equal simulate); refused before any run starts.
  auto r = doblab_cli("sweep " + kFig5 + " --grid controller.alpha=1:2:3 --observe run --set mode=realtime --out /tmp/x");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--observe run needs mode: lockstep"), std::string::npos) << r.output;
  r = doblab_cli("sweep " + kFig5 + " --grid controller.alpha=1:2:3 --observe bogus --out /tmp/x");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--observe must be simulate, run or none"), std::string::npos) << r.output;
  r = doblab_cli("sweep " + kFig5 + " --grid controller.alpha=1:2 --out /tmp/x");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("must be lo:hi:n or lo:hi:n:log"), std::string::npos) << r.output;
  r = doblab_cli("sweep " + kFig5 + " --grid controller.alpha=1:2:3 --refine controller.kp --out /tmp/x");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("is not one of the --grid keys"), std::string::npos) << r.output;
  r = doblab_cli("sweep " + kFig5 + " --grid controller.alpha=1:2:3");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(AnalysisSweep, RefinedObservedBoundaryIsTheAnalysisIntervalWithAndWithoutDelay) {
  for (const char* delay : {"0", "1"}) {
    const fs::path dir = fs::temp_directory_path() / ("doblab-sweep-" + std::to_string(getpid()) + "-" + delay);
    fs::remove_all(dir);
    const std::string set = std::string("--set network.command_delay.samples=") + delay;
    const auto r = doblab_cli("sweep " + kFig5 + " " + set +
                              " --grid controller.alpha=0.003:4:12:log --refine controller.alpha --jobs 2 --out " +
                              dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(dir / "sweep.json");
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["points"].size(), 12u);
    EXPECT_EQ(j["agreement"]["agree"].get<int>(), 12) << r.output;
    // The analysis' stable α interval of the same scenario.
    const Scenario s = load_scenario(kFig5, {std::string("network.command_delay.samples=") + delay});
    const auto intervals = discrete_alpha_intervals(LoopParams::from(s));
    ASSERT_EQ(intervals.size(), 1u);
    ASSERT_TRUE(intervals[0].hi);
    ASSERT_EQ(j["boundaries"].size(), 2u) << r.output;
    const double ends[2] = {intervals[0].lo, *intervals[0].hi};
    for (int i = 0; i < 2; ++i) {
      const auto& b = j["boundaries"][static_cast<std::size_t>(i)];
      ASSERT_FALSE(b["observed"].is_null()) << r.output;
      EXPECT_NEAR(b["observed"].get<double>(), ends[i], 0.01 * ends[i]) << "delay " << delay << "\n" << r.output;
      EXPECT_NEAR(b["predicted"].get<double>(), ends[i], 1e-8 * ends[i]) << "delay " << delay;
    }
    // sweep.csv: header + one row per point
    std::ifstream csv(dir / "sweep.csv");
    std::string line;
    int rows = 0;
    std::getline(csv, line);
    EXPECT_EQ(line.rfind("controller.alpha,max_pole_modulus,", 0), 0u) << line;
    while (std::getline(csv, line)) ++rows;
    EXPECT_EQ(rows, 12);
    fs::remove_all(dir);
  }
}

// Viscous friction b·q̇ is linear and in G_P(z) (the exact ZoH of K_τ/(J_m s² + b s)): Fig. 6 with
// b = 0.002 and no Coulomb friction has its lower α boundary at 0.0368473 (an independent
// matrix-exponential model of the same loop; without b in G_P the analysis said 0.0374972), and
// the observed one (simulate, --refine) is within 0.1 % of it. With Coulomb friction the two
// differ by more than the bisection's resolution, and the sweep says what is outside the model.
TEST(AnalysisSweep, ViscousFrictionIsInTheModelAndADifferenceNamesWhatIsNot) {
  const std::string fig6 = std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig6_regulation.yaml";
  for (const char* coulomb : {"0", "0.05"}) {
    const fs::path dir = fs::temp_directory_path() / ("doblab-sweep-viscous-" + std::to_string(getpid()) + "-" + coulomb);
    fs::remove_all(dir);
    const auto r = doblab_cli("sweep " + fig6 + " --set plant.disturbance.friction.coulomb=" + coulomb +
                              " --grid controller.alpha=0.02:0.06:5 --refine controller.alpha --jobs 2 --out " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(dir / "sweep.json");
    const auto j = nlohmann::json::parse(in);
    ASSERT_EQ(j["boundaries"].size(), 1u) << r.output;
    const auto& b = j["boundaries"][0];
    EXPECT_NEAR(b["predicted"].get<double>(), 0.0368473, 1e-4 * 0.0368473) << r.output;
    ASSERT_TRUE(b["observed"].is_number()) << r.output;
    if (std::string(coulomb) == "0") {
      EXPECT_NEAR(b["observed"].get<double>(), 0.0368473, 1e-3 * 0.0368473) << r.output;
      EXPECT_FALSE(b.contains("outside_model")) << b.dump();
    } else {
      ASSERT_TRUE(b.contains("outside_model")) << b.dump();
      EXPECT_EQ(b["outside_model"], nlohmann::json::array({"Coulomb friction F_c = 0.05 N·m"}));
      EXPECT_NE(r.output.find("outside the linear model this scenario has Coulomb friction F_c = 0.05 N·m"), std::string::npos)
          << r.output;
    }
    fs::remove_all(dir);
  }
}

// A robot's sweep point (docs/design.md §12) is about one joint: a grid key of that joint
// (axes[1].controller.dob.bandwidth), the joint's decoupled loop at M_ii of the initial
// configuration as the prediction (the analysis of that single-axis loop, exactly), the joint's
// rows of the coupled arm's simulate as the observation, and the workspace verdict beside them.
TEST(AnalysisSweep, ARobotPointPredictsAndObservesOneJoint) {
  SweepSetup setup{test::fixture("arm_short.yaml"), {"faults=[]"}, true, {}};
  setup.joint = 1;
  for (const double g : {300.0, 6000.0}) {
    const Assignment values{{"axes[1].controller.dob.bandwidth", g}};
    const SweepPoint p = evaluate_point(setup, values);
    ASSERT_TRUE(p.error.empty()) << p.error;
    const Scenario s = load_scenario(setup.config, {"faults=[]", "axes[1].controller.dob.bandwidth=" + std::to_string(g)});
    const Scenario loop = decoupled_joint(s, 1, joint_range(s, 1).inertia_initial);
    const OuterLoopResult want = analyze_outer(LoopParams::from(loop));
    EXPECT_EQ(p.max_pole_modulus, want.max_pole_modulus) << g;
    EXPECT_EQ(p.predicted_stable, want.stable) << g;
    ASSERT_TRUE(p.workspace_stable.has_value());
    EXPECT_EQ(*p.workspace_stable, analyze_joints(s)[1].stable_over_workspace) << g;
    ASSERT_TRUE(p.observed);
    EXPECT_TRUE(p.agree) << g << ": predicted " << p.predicted_class << ", observed " << p.observed_class;
    if (g == 300.0) {
      EXPECT_TRUE(p.predicted_stable);
      EXPECT_EQ(p.observed_class, "decaying");
    } else {
      EXPECT_FALSE(p.predicted_stable);  // x = α·g·T_s far past 2
      EXPECT_TRUE(p.diverged || p.observed_class == "growing") << p.observed_class;
    }
  }
  setup.joint = 2;
  EXPECT_NE(evaluate_point(setup, {{"axes[1].controller.dob.bandwidth", 300.0}}).error.find("--joint 2"), std::string::npos);
}

// From the CLI: a robot's sweep names its joint (--joint) and writes each point's workspace
// verdict; without --joint it is refused, naming the choice.
TEST(AnalysisSweep, ARobotSweepFromTheCliNeedsItsJoint) {
  test::TempDir out;
  const std::string arm = test::fixture("arm_short.yaml");
  auto r = doblab_cli("sweep " + arm + " --grid 'axes[1].controller.dob.bandwidth=300,6000' --out " + out.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("choose the joint to predict and observe with --joint 0..1"), std::string::npos) << r.output;
  r = doblab_cli("sweep " + arm + " --joint 1 --grid 'axes[1].controller.dob.bandwidth=300,6000' --jobs 1 --out " + out.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::read_text(out.str() + "/sweep.json"));
  ASSERT_EQ(j["points"].size(), 2u);
  EXPECT_EQ(j["points"][0]["predicted"]["stable"], true);
  EXPECT_EQ(j["points"][1]["predicted"]["stable"], false);
  for (const auto& p : j["points"]) {
    EXPECT_TRUE(p["predicted"]["workspace_stable"].is_boolean()) << p.dump();
    EXPECT_EQ(p["agree"], true) << p.dump();
  }
}
