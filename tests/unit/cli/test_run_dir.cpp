// Run directories that cannot be mixed (the real binary): a --out that holds a finished run is
// refused naming it, --force clears doblab's files there (and only those) first; SIGINT during a
// simulate leaves neither a partial nor a temporary file.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "launch/process.hpp"
#include "tests/unit/test_support.hpp"

namespace fs = std::filesystem;

TEST(RunDir, AFinishedRunIsRefusedAndForceClearsOnlyDoblabsFiles) {
  doblab::test::TempDir dir;
  const std::string out = dir.str() + "/r";
  const std::string sim = doblab::test::doblab_bin() + " simulate " + doblab::test::kFig5 + " --set duration=0.05 --out " + out;
  ASSERT_EQ(doblab::test::run_command(sim).exit_code, 0);
  const auto again = doblab::test::run_command(sim);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.output.find(out + " holds a finished run (doblab simulate) of " + doblab::test::kFig5), std::string::npos)
      << again.output;
  EXPECT_NE(again.output.find("--force"), std::string::npos);
  std::ofstream(out + "/notes.txt") << "mine\n";
  std::ofstream(out + "/timing.csv") << "stale\n";  // a file of an older run that simulate does not write
  const auto forced = doblab::test::run_command(sim + " --force --set duration=0.02");
  ASSERT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_TRUE(fs::exists(out + "/notes.txt"));  // not doblab's: kept
  EXPECT_FALSE(fs::exists(out + "/timing.csv"));  // the older run's: gone, not mixed in
  int rows = 0;
  std::ifstream in(out + "/trajectory.csv");
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 1 + 20);  // the new run's 20 samples (T_s = 1 ms), not the old 50
}

TEST(RunDir, SigintDuringSimulateLeavesNoFile) {
  doblab::test::TempDir dir;
  const std::string out = dir.str() + "/r";
  const pid_t pid = doblab::cli::spawn_process(
      doblab::test::doblab_bin(),
      {"simulate", doblab::test::paper("fig6_regulation.yaml"), "--set", "duration=1000", "--out", out},
      dir.str() + "/log", dir.str() + "/log");
  ASSERT_GT(pid, 0);
  // wait (bounded) until the trajectory's temporary file exists: the run is writing
  bool writing = false;
  for (int i = 0; i < 200 && !writing; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec)) writing = writing || e.path().filename().string().find(".tmp-") != std::string::npos;
  }
  ASSERT_TRUE(writing);
  ::kill(pid, SIGINT);
  int status = 0;
  for (int i = 0; i < 400 && ::waitpid(pid, &status, WNOHANG) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  ASSERT_TRUE(WIFEXITED(status)) << "still running or killed";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().filename().string(), ".doblab-run.lock") << "left behind: " << e.path();
  }
}
