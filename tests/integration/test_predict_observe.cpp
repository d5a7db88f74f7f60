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
  // 2.9 and 3.5 grow and diverge within ~120 samples (class diverged, which agrees with growing).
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
  EXPECT_EQ(classes, (std::set<std::string>{"decaying", "diverged"}));
  EXPECT_EQ(sessions.size(), 4u);  // each run its own session
  expect_nothing_left(domain);
}

// Fig. 5 at g_DOb = 2001 (x = 2.001, predicted growing at 0.00133/sample): the growing mode hides
// from the error and shows in I and τ̂. A lockstep run, `check` of it and the dashboard's JSON of
// it all say growing, with no settling time.
TEST(PredictObserve, AModeHiddenFromTheErrorIsGrowingInARunInCheckAndOnTheDashboard) {
  TempDir run_dir, check_dir;
  const TestDomain domain;
  const std::string g = " --set controller.dob.bandwidth=2001";
  const auto run = doblab_run(paper("fig5.yaml"), run_dir.str(), domain, g);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output.find("did not diverge"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("observed: growing (in "), std::string::npos) << run.output;
  const json sum = read_json(run_dir.str() + "/summary.json");
  EXPECT_EQ(sum["observed"]["classification"], "growing") << sum["observed"].dump();
  EXPECT_EQ(sum["observed"]["signals"]["error"]["classification"], "decaying");
  EXPECT_NEAR(sum["observed"]["growth_rate_per_sample"].get<double>(), sum["predicted"]["growth_rate_per_sample"].get<double>(),
              1e-3 * sum["predicted"]["growth_rate_per_sample"].get<double>());
  EXPECT_TRUE(sum["settling_time_2pct"].is_null());
  EXPECT_TRUE(sum["overshoot_pct"].is_null());

  // check: a scenario file that expects it unstable and growing, run distributed
  const std::string scenario = check_dir.str() + "/fig5_g2001.yaml";
  write_text(scenario, read_text(paper("fig5.yaml")) + "\nexpect: {stable: false, classification: growing}\n");
  const std::string out = check_dir.str() + "/out";
  const auto c = run_command("timeout -k 10 300 " + doblab_bin() + " check " + scenario + " --mode run --timeout 120 --out " +
                             out + g + " --set network.domain=" + std::to_string(domain.id()));
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_TRUE(read_json(out + "/check.json")["pass"].get<bool>()) << c.output;

  // the dashboard serves the run's summary as the page gets it (bounded, the server ended by PID)
  const std::string log = check_dir.str() + "/dashboard.log";
  const auto d = run_command("timeout -k 5 40 " + doblab_bin() + " dashboard " + run_dir.str() +
                             " --http 127.0.0.1:0 --timeout 30 > " + log + " & pid=$!; url=; for i in $(seq 200); do "
                             "url=$(grep -o 'http://[0-9.:]*' " + log + "); [ -n \"$url\" ] && break; sleep 0.05; done; "
                             "curl -s --max-time 10 $url/api/run/0; kill $pid");
  const json page = json::parse(d.output.substr(std::min(d.output.find('{'), d.output.size())), nullptr, false);
  ASSERT_FALSE(page.is_discarded()) << d.output.substr(0, 400);
  EXPECT_EQ(page["meta"]["summary"]["observed"]["classification"], "growing");
  EXPECT_TRUE(page["meta"]["summary"]["settling_time_2pct"].is_null());
  expect_nothing_left(domain);
}

// A realtime run is judged against the loop delay it measured: summary.json's verdict says so,
// names the delay (the measured mean, the middleware's share included) and its prediction, keeps
// the configured verdict beside it, and `check` reports it as a result of its own.
TEST(PredictObserve, ARealtimeRunIsJudgedAtTheLoopDelayItMeasured) {
  TempDir dir;
  const TestDomain domain;
  const std::string scenario = dir.str() + "/fig5_realtime.yaml";
  write_text(scenario, read_text(paper("fig5.yaml")) + "\nexpect: {stable: true}\n");
  const std::string out = dir.str() + "/out";
  const auto c = run_command("timeout -k 10 300 " + doblab_bin() + " check " + scenario +
                             " --mode run --timeout 120 --out " + out + " --set mode=realtime --set duration=1" +
                             " --set network.command_delay.fraction=0.3 --set network.domain=" + std::to_string(domain.id()));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const json check = read_json(out + "/check.json");
  const json run = read_json(check["results"][0]["run_dir"].get<std::string>() + "/summary.json");
  const json& v = run["verdict"];
  ASSERT_TRUE(v.is_object()) << run.dump();
  EXPECT_EQ(v["against"], "measured loop delay");
  const double measured = v["loop_delay_samples"].get<double>();
  EXPECT_EQ(measured, run["prediction_measured_latency"]["loop_delay_samples"].get<double>());
  EXPECT_GT(measured, 0.3);  // the injected 0.3 samples plus the middleware's latency
  EXPECT_EQ(v["predicted"], run["prediction_measured_latency"]["prediction"]["classification"]);
  EXPECT_EQ(v["configured"]["against"], "configured loop delay");
  EXPECT_EQ(v["agrees"], true);
  bool row = false;
  for (const auto& r : check["results"][0]["results"]) {
    if (r["expectation"].get<std::string>().rfind("prediction at the measured loop delay (", 0) == 0) {
      row = true;
      EXPECT_EQ(r["pass"], true) << r.dump();
      EXPECT_EQ(r["expected"], v["predicted"]);
    }
  }
  EXPECT_TRUE(row) << check.dump(2);
  expect_nothing_left(domain);
}
