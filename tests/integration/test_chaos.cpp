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

// A monitor killed after the controller crashed for good: the crashed controller's records
// exist only in the killed monitor, so it writes every row it holds one for before the launcher
// kills it (fault_ready); the restarted monitor then waits for the plant alone (it waited for the
// dead controller, exit 3) and continues the record. The crash at k 150 falls inside a telemetry
// batch (100), so rows 100-149 were joined in the first monitor only: they were lost and the run
// differed from simulate while saying deterministic: true.
TEST(Chaos, AMonitorKilledAfterAControllerCrashKeepsTheDeadControllersRecords) {
  TempDir out, run_dir, sim_dir;
  const TestDomain domain;
  const std::string base = out.str() + "/chaos-base.yaml";
  std::ofstream(base) << kChaosBaseScenario;
  const std::string faults =
      "--set 'faults=[{kind: controller_crash, at: 0.15}, {kind: monitor_crash, at: 0.16}, {kind: monitor_restart, at: 0.25}]'";
  ASSERT_EQ(doblab_simulate(base, sim_dir.str(), faults).exit_code, 0);
  const auto run = doblab_run(base, run_dir.str(), domain, faults, 120);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  const auto summary = read_json(run_dir.str() + "/summary.json");
  EXPECT_TRUE(summary["deterministic"].get<bool>()) << summary["nondeterministic_reason"];
  EXPECT_EQ(summary["record"]["rows"], 400);
  expect_nothing_left(domain);
}
