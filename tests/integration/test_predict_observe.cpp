// Predict, then observe, with the distributed loop: a recorded lockstep run
// with a known fractional delay is predicted exactly by `analyze --latency-from`, and
// `sweep --observe run` (several lockstep `doblab run` at once) observes what simulate observes.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/integration/run_support.hpp"

using namespace doblab::test;
using nlohmann::json;

namespace {
json analyze_json(const std::string& args) {
  const auto r = run_command(doblab_bin() + " analyze " + args + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return json::parse(r.output.substr(r.output.find('{')), nullptr, false);
}
}  // namespace

TEST(PredictObserve, LockstepRunWithAFractionalDelayIsPredictedExactlyFromItsRecord) {
  TempDir run_dir;
  const TestDomain domain;
  const std::string delays = "--set network.command_delay.fraction=0.37 --set network.state_delay.fraction=0.21";
  const auto run = doblab_run(paper("fig5.yaml"), run_dir.str(), domain, delays);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json with_delay = analyze_json(paper("fig5.yaml") + " " + delays);
  const json from_run = analyze_json(paper("fig5.yaml") + " --latency-from " + run_dir.str());
  const auto& a = with_delay["outer"]["poles"];
  const auto& b = from_run["outer"]["poles"];
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i][0].get<double>(), b[i][0].get<double>(), 1e-12) << i;
    EXPECT_NEAR(a[i][1].get<double>(), b[i][1].get<double>(), 1e-12) << i;
  }
  EXPECT_EQ(from_run["latency_from"]["mode"], "lockstep");
  EXPECT_NEAR(from_run["latency_from"]["loop_delay_samples"].get<double>(), 0.58, 1e-12);
  expect_nothing_left(domain);
}

TEST(PredictObserve, SweepObservedByLockstepRunsClassifiesAsSimulateDoes) {
  TempDir sim_dir, run_dir;
  const TestDomain domain;
  // Fig. 5: the stable α interval is (0.00438, 2.667): 0.3 and 1 decay (3450 samples each),
  // 2.9 and 3.5 grow and diverge within ~120 samples.
  const std::string grid = " --grid controller.alpha=0.3,1,2.9,3.5 --jobs 2 --set network.domain=" + std::to_string(domain.id());
  const auto sim = run_command("timeout -k 10 300 " + doblab_bin() + " sweep " + paper("fig5.yaml") + grid +
                               " --observe simulate --out " + sim_dir.str());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto run = run_command("timeout -k 10 600 " + doblab_bin() + " sweep " + paper("fig5.yaml") + grid +
                               " --observe run --out " + run_dir.str());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json s = read_json(sim_dir.str() + "/sweep.json");
  const json r = read_json(run_dir.str() + "/sweep.json");
  EXPECT_EQ(r["observe"], "run");
  ASSERT_EQ(s["points"].size(), 4u);
  ASSERT_EQ(r["points"].size(), 4u);
  std::set<std::string> classes, sessions;
  for (std::size_t i = 0; i < 4; ++i) {
    const json& ps = s["points"][i];
    const json& pr = r["points"][i];
    ASSERT_FALSE(pr.contains("error")) << pr.dump();
    EXPECT_EQ(ps["observed"]["classification"], pr["observed"]["classification"]) << i;
    if (!pr["observed"]["diverged"].get<bool>()) {
      // a run stops a divergence at 1e6 rad, simulate at 1e12 (sweep.hpp); otherwise bit for bit
      EXPECT_EQ(ps["observed"]["samples"], pr["observed"]["samples"]) << i;
      EXPECT_EQ(ps["observed"]["growth_rate_per_sample"], pr["observed"]["growth_rate_per_sample"]) << i;
    }
    EXPECT_EQ(pr["agree"], true) << pr.dump();
    classes.insert(pr["observed"]["classification"].get<std::string>());
    const json summary = read_json(pr["observed"]["run_dir"].get<std::string>() + "/summary.json");
    EXPECT_EQ(summary["command"], "run");
    EXPECT_TRUE(summary.value("deterministic", false));
    sessions.insert(read_json(pr["observed"]["run_dir"].get<std::string>() + "/run.json").value("run_id", std::string()));
  }
  EXPECT_EQ(classes, (std::set<std::string>{"decaying", "growing"}));
  EXPECT_EQ(sessions.size(), 4u);  // each run its own session
  expect_nothing_left(domain);
}
