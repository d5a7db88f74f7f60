// launch/process.hpp: the one bounded child wait of the CLI (launcher, bench) and the executables'
// directory. Real children (/bin/sh, /bin/sleep); the bounds are far below the children's own
// run time, so a wait that did not signal would be seen as a hang of that length, not a pass.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>

#include "launch/process.hpp"
#include "core/base/install_layout.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab::cli;

TEST(CliProcess, WaitChildReportsTheExitCode) {
  const ChildExit f = wait_child(spawn_process("/bin/sh", {"-c", "exit 3"}, "", ""), 30.0);
  EXPECT_EQ(f.exit_code, 3);
  EXPECT_FALSE(f.timed_out);
  EXPECT_FALSE(f.interrupted);
  EXPECT_FALSE(f.ok());
  EXPECT_EQ(f.describe(), "exit code 3");
  EXPECT_TRUE(wait_child(spawn_process("/bin/sh", {"-c", "exit 0"}, "", ""), 30.0).ok());
}

TEST(CliProcess, WaitChildStopsAChildPastItsBoundWithSigterm) {
  const ChildExit f = wait_child(spawn_process("/bin/sleep", {"60"}, "", ""), 0.1, 30.0);
  EXPECT_TRUE(f.timed_out);
  EXPECT_EQ(f.exit_code, -1);  // ended by the signal, reaped
  EXPECT_FALSE(f.ok());
  EXPECT_EQ(f.describe(), "exceeded its time bound and was killed");
  EXPECT_LT(f.seconds, 30.0);  // SIGTERM did it, not the SIGKILL after the grace
}

TEST(CliProcess, WaitChildEscalatesToSigkillWhenSigtermIsIgnored) {
  // SIG_IGN survives exec: this sleep ignores SIGTERM and ends only by SIGKILL.
  const ChildExit f = wait_child(spawn_process("/bin/sh", {"-c", "trap '' TERM; exec /bin/sleep 60"}, "", ""), 0.2, 0.3);
  EXPECT_TRUE(f.timed_out);
  EXPECT_EQ(f.exit_code, -1);
  EXPECT_GE(f.seconds, 0.5);  // bound + grace elapsed before the kill
  EXPECT_LT(f.seconds, 60.0);
}

TEST(CliProcess, WaitChildWithoutGraceKillsAtOnce) {
  const ChildExit f = wait_child(spawn_process("/bin/sh", {"-c", "trap '' TERM; exec /bin/sleep 60"}, "", ""), 0.1, 0.0);
  EXPECT_TRUE(f.timed_out);
  EXPECT_EQ(f.exit_code, -1);
  EXPECT_LT(f.seconds, 60.0);
}

TEST(CliProcess, WaitChildEndsOnTheInterruptFlag) {
  std::atomic<int> interrupt{2};  // as if SIGINT came
  const ChildExit f = wait_child(spawn_process("/bin/sleep", {"60"}, "", ""), 600.0, 30.0, &interrupt);
  EXPECT_TRUE(f.interrupted);
  EXPECT_FALSE(f.timed_out);
  EXPECT_EQ(f.describe(), "interrupted");
  EXPECT_LT(f.seconds, 60.0);
}

TEST(CliProcess, SpawnRedirectsOutputAndAFailedExecExits127) {
  doblab::test::TempDir dir;
  const std::string out = dir.path.string() + "/out.txt";
  ASSERT_TRUE(wait_child(spawn_process("/bin/sh", {"-c", "echo one; echo two >&2"}, out, out), 30.0).ok());
  EXPECT_EQ(read_text_file(out), "one\ntwo\n");
  EXPECT_EQ(tail_of_file(out, 4), "...two\n");
  const ChildExit f = wait_child(spawn_process(dir.path.string() + "/no-such-program", {}, "/dev/null", "/dev/null"), 30.0);
  EXPECT_EQ(f.exit_code, 127);
}

TEST(CliProcess, SiblingExecutableIsInTheRunningExecutablesDirectory) {
  const std::filesystem::path p = sibling_executable("doblab-plant");
  EXPECT_EQ(p.filename(), "doblab-plant");
  EXPECT_EQ(p.parent_path(), doblab::bin_dir());
}
