// The lockstep property over random valid fault timelines (docs/faults.md, `doblab check
// --chaos`): 48 timelines per CI run (seeds 1 and 2, 24 each), each a `doblab run` over Fast DDS
// that must equal `doblab simulate` byte for byte and say deterministic: true.
#include <gtest/gtest.h>

#include <fstream>

#include "core/scenario/chaos_timeline.hpp"
#include "core/rundir/run_output.hpp"
#include "tests/integration/run_support.hpp"

using namespace doblab;
using namespace doblab::test;

namespace {

void expect_chaos_passes(int seed, int count) {
  TempDir out;
  const TestDomain domain;
  const auto r = run_command("timeout -k 10 280 " + doblab_bin() + " check --chaos " + std::to_string(count) +
                             " --seed " + std::to_string(seed) + " --out " + out.str() +
                             " --timeout 60 --set network.domain=" + std::to_string(domain.id()) + " 2>&1");
  std::cout << r.output;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(out.str() + "/chaos.json");
  EXPECT_EQ(j["timelines"], count);
  EXPECT_EQ(j["equal"], count) << j.dump(2);
  ASSERT_EQ(j["cases"].size(), static_cast<std::size_t>(count));
  for (const auto& c : j["cases"]) {
    EXPECT_TRUE(c["equal"].get<bool>()) << c.dump(2);
    // the run really ran over DDS: a run directory with the nodes' logs and a full record
    EXPECT_TRUE(std::filesystem::exists(c["dir"].get<std::string>() + "/run/plant.log")) << c.dump(2);
  }
  expect_nothing_left(domain);
}

}  // namespace

TEST(Chaos, RandomTimelinesSeed1LockstepRunsEqualSimulate) { expect_chaos_passes(1, 24); }

TEST(Chaos, RandomTimelinesSeed2LockstepRunsEqualSimulate) { expect_chaos_passes(2, 24); }

TEST(Chaos, BadArgumentsExitTwo) {
  TempDir out;
  for (const std::string args : {"--chaos 0", "--chaos 2.5", "--chaos 3 a.yaml b.yaml", "--chaos 3 --mode run",
                                 "--chaos 3 --seed -1"}) {
    const auto r = run_command(doblab_bin() + " check " + args + " --out " + out.str() + " 2>&1");
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  }
  // a realtime base is refused before anything runs
  const auto r = run_command(doblab_bin() + " check --chaos 1 " + fig6() + " --set mode=realtime --out " + out.str() + " 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--chaos checks lockstep runs"), std::string::npos) << r.output;
}

// A monitor restarted after the controller crashed for good waits for the plant alone (it
// waited for the dead controller, exit 3, and the run failed). Its record has every sample;
// whether the dead controller's columns are all there depends on what the first monitor had
// written (outside the property, docs/faults.md), so the plant's truth is compared here.
TEST(Chaos, ARestartedMonitorDoesNotWaitForAControllerCrashedForGood) {
  TempDir out, run_dir, sim_dir;
  const TestDomain domain;
  const std::string base = out.str() + "/chaos-base.yaml";
  std::ofstream(base) << kChaosBaseScenario;
  const std::string faults =
      "--set 'faults=[{kind: controller_crash, at: 0.1}, {kind: monitor_crash, at: 0.2}, {kind: monitor_restart, at: 0.25}]'";
  ASSERT_EQ(doblab_simulate(base, sim_dir.str(), faults).exit_code, 0);
  const auto run = doblab_run(base, run_dir.str(), domain, faults, 120);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto sim = read_trajectory_csv(sim_dir.str() + "/trajectory.csv");
  const auto got = read_trajectory_csv(run_dir.str() + "/trajectory.csv");
  ASSERT_EQ(got.size(), sim.size());
  for (std::size_t i = 0; i < sim.size(); ++i) {
    ASSERT_EQ(got[i].k, sim[i].k);
    EXPECT_EQ(got[i].q, sim[i].q) << i;  // the plant's truth, bit for bit
    EXPECT_EQ(got[i].current_applied, sim[i].current_applied) << i;
  }
  expect_nothing_left(domain);
}
