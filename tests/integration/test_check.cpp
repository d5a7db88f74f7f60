// `doblab check` (cli/check.cpp) end to end: the scenario library passes in simulate mode, a
// broken expectation fails with exit 1, bad input exits 2, and two scenarios pass distributed
// (`--mode run`, lockstep over Fast DDS) with the same trajectory as `simulate`.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/integration/run_support.hpp"

using namespace doblab;
using namespace doblab::test;
using nlohmann::json;

namespace {

std::string scenarios(const std::string& name = "") {
  return std::string(DOBLAB_SOURCE_DIR) + "/config/scenarios" + (name.empty() ? "" : "/" + name);
}

CommandResult check(const std::string& args, int seconds = 300) {
  return run_command("timeout -k 10 " + std::to_string(seconds) + " " + doblab_bin() + " check " + args);
}

// The results of one scenario in check.json.
json results_of(const json& c, const std::string& name) {
  for (const auto& s : c["results"]) {
    if (s["name"] == name) return s;
  }
  ADD_FAILURE() << name << " not in check.json";
  return json::object();
}

}  // namespace

TEST(Check, LibraryPassesInSimulate) {
  TempDir out;
  const auto r = check(scenarios() + " --out " + out.str());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const json c = read_json(out.str() + "/check.json");
  EXPECT_EQ(c["mode"], "simulate");
  EXPECT_TRUE(c["pass"].get<bool>());
  EXPECT_GE(c["scenarios"].get<int>(), 12);
  EXPECT_EQ(c["scenarios_failed"], 0);
  EXPECT_GE(c["expectations_passed"].get<int>(), 80);
  for (const auto& s : c["results"]) {
    EXPECT_FALSE(s["about"].get<std::string>().empty()) << s["file"];
    EXPECT_TRUE(std::filesystem::exists(s["run_dir"].get<std::string>() + "/events.jsonl")) << s["file"];
  }
  // The table names every scenario.
  EXPECT_NE(r.output.find("inertia-x-past-2"), std::string::npos);
  EXPECT_NE(r.output.find("predicted.unstable_from"), std::string::npos);
}

TEST(Check, BrokenExpectationFailsWithExit1) {
  TempDir out;
  // inertia doubling: the error after 0.8 s is 3.2e-5 rad; a bound of 1e-9 must fail, the rest hold.
  const auto r = check(scenarios("inertia_doubling.yaml") + " --out " + out.str() +
                       " --set expect.max_abs_error_after.max=1e-9");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("FAIL"), std::string::npos) << r.output;
  const json c = read_json(out.str() + "/check.json");
  EXPECT_FALSE(c["pass"].get<bool>());
  EXPECT_EQ(c["expectations_failed"], 1);
  const json s = results_of(c, "inertia-doubling");
  int failed = 0;
  for (const auto& x : s["results"]) {
    if (!x["pass"].get<bool>()) {
      ++failed;
      EXPECT_EQ(x["expectation"], "max_abs error [0.8 s, end]");
      EXPECT_EQ(x["expected"], "<= 1e-09");
      EXPECT_NEAR(std::stod(x["observed"].get<std::string>()), 3.2e-5, 0.3e-5);
    }
  }
  EXPECT_EQ(failed, 1);
  // and a prediction that contradicts the analysis
  TempDir out2;
  const auto p = check(scenarios("inertia_x_past_2.yaml") + " --out " + out2.str() +
                       " --set expect.predicted.unstable_from=0.5");
  EXPECT_EQ(p.exit_code, 1) << p.output;
}

TEST(Check, BadInputExits2BeforeAnyRun) {
  TempDir out;
  const auto missing = check(out.str() + "/nope.yaml --out " + out.str());
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("nope.yaml: no such file or directory"), std::string::npos) << missing.output;
  // a scenario without expect: (and a good one before it: nothing runs)
  const auto no_expect = check(scenarios("latency_spike.yaml") + " " + paper("fig5.yaml") + " --out " + out.str());
  EXPECT_EQ(no_expect.exit_code, 2) << no_expect.output;
  EXPECT_NE(no_expect.output.find("fig5.yaml: expect: is missing"), std::string::npos) << no_expect.output;
  EXPECT_FALSE(std::filesystem::exists(out.str() + "/check.json"));
  EXPECT_FALSE(std::filesystem::exists(out.str() + "/latency_spike"));
  // an unknown key in expect:
  const auto unknown = check(scenarios("latency_spike.yaml") + " --out " + out.str() + " --set expect.rms_eror.max=1");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("--set expect.rms_eror.max: expect.rms_eror: unknown key, did you mean 'rms_error'?"),
            std::string::npos)
      << unknown.output;
  const auto mode = check(scenarios() + " --mode fast");
  EXPECT_EQ(mode.exit_code, 2) << mode.output;
  EXPECT_NE(mode.output.find("--mode must be simulate or run, got 'fast'"), std::string::npos) << mode.output;
  const auto none = check("--out " + out.str());
  EXPECT_EQ(none.exit_code, 2) << none.output;
  // a directory without scenarios
  std::filesystem::create_directories(out.str() + "/empty");
  const auto empty = check(out.str() + "/empty --out " + out.str());
  EXPECT_EQ(empty.exit_code, 2) << empty.output;
  EXPECT_NE(empty.output.find("no scenario files"), std::string::npos) << empty.output;
}

// Distributed: a lockstep `doblab run` per scenario; the expectations hold there too, and the
// trajectory equals simulate's bit for bit. A process fault (warm restart: the launcher kills and
// restarts the controller, the plant holds time) and a plant-side fault (a latency spike).
TEST(Check, TwoScenariosPassDistributed) {
  TempDir run_out, sim_out;
  const TestDomain domain;
  const std::string files = scenarios("controller_warm_restart.yaml") + " " + scenarios("latency_spike.yaml");
  const auto run = check(files + " --mode run --timeout 240 --out " + run_out.str() + " --set network.domain=" +
                             std::to_string(domain.id()),
                         560);
  EXPECT_EQ(run.exit_code, 0) << run.output << read_text(run_out.str() + "/controller_warm_restart.log");
  const json c = read_json(run_out.str() + "/check.json");
  EXPECT_EQ(c["mode"], "run");
  EXPECT_TRUE(c["pass"].get<bool>()) << c.dump(2);
  const auto sim = check(files + " --out " + sim_out.str());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  for (const char* name : {"controller_warm_restart", "latency_spike"}) {
    expect_same_trajectory(sim_out.str() + "/" + name + "/trajectory.csv", run_out.str() + "/" + name + "/trajectory.csv");
  }
  expect_nothing_left(domain);
}
