// One writer per output directory (core/base/run_dir_lock.hpp): a second lock fails, also in another
// process (`doblab simulate --out` into a directory this test holds exits 2 and writes nothing),
// and the lock goes with its process.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "core/base/run_dir_lock.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::test;

TEST(RunDirLock, ASecondWriterIsRefusedUntilTheFirstProcessEnds) {
  TempDir d;
  // A child takes the lock and ends: the lock ends with it.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(lock_run_dir(d.str()) ? 1 : 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);

  ASSERT_FALSE(lock_run_dir(d.str()).has_value());  // free again: this process holds it now
  const auto second = lock_run_dir(d.str());
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(*second, "another doblab run or simulate is writing into " + d.str() + " (choose another --out)");

  const auto r = run_command(doblab_bin() + " simulate " + paper("fig6_regulation.yaml") + " --set duration=0.01 --out " + d.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("another doblab run or simulate is writing into " + d.str()), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(d.path / "trajectory.csv"));

  const auto missing = lock_run_dir(d.str() + "/no/such/dir");
  ASSERT_TRUE(missing.has_value());
  EXPECT_NE(missing->find("No such file or directory"), std::string::npos) << *missing;
}
