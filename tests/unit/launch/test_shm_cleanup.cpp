// The launcher's shared-memory cleanup (launch/shm_cleanup.hpp): it removes the Fast DDS files a
// dead node held, and nothing else — not a live process's, not an unheld stranger's (which
// `fastdds shm clean` would remove).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "launch/shm_cleanup.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::cli;
namespace fs = std::filesystem;

TEST(ShmCleanup, LockNamesMapToTheFilesTheyGuard) {
  EXPECT_EQ(shm_files_of_lock("fastrtps_25af97e4babe4a83_el"),
            (std::vector<std::string>{"fastrtps_25af97e4babe4a83", "fastrtps_25af97e4babe4a83_el"}));
  EXPECT_EQ(shm_files_of_lock("fastrtps_port7413_sl"),
            (std::vector<std::string>{"fastrtps_port7413", "fastrtps_port7413_el", "fastrtps_port7413_sl",
                                      "sem.fastrtps_port7413_mutex"}));
  for (const char* not_a_lock : {"fastrtps_25af97e4babe4a83", "fastrtps_25af97e4babe4a8_el", "fastrtps_25AF97E4BABE4A83_el",
                                 "fastrtps_port123456_el", "fastrtps_portx_el", "other_25af97e4babe4a83_el",
                                 "fastrtps_25af97e4babe4a83_sl", "fastrtps_../../x_el"}) {
    EXPECT_TRUE(shm_files_of_lock(not_a_lock).empty()) << not_a_lock;
  }
}

TEST(ShmCleanup, ParsesFlocksOfProcLocks) {
  const auto m = parse_proc_locks(
      "1: FLOCK  ADVISORY  WRITE 5119 00:1b:15058 0 EOF\n"
      "2: POSIX  ADVISORY  WRITE 5119 00:1b:999 0 EOF\n"
      "3: FLOCK  ADVISORY  READ  77 fe:00:10954463 0 EOF\n"
      "3: -> FLOCK  ADVISORY  WRITE 78 fe:00:10954463 0 EOF\n");
  ASSERT_EQ(m.size(), 2u);
  ASSERT_EQ(m.at(5119).size(), 1u);
  EXPECT_EQ(m.at(5119).begin()->minor, 0x1bu);
  EXPECT_EQ(m.at(5119).begin()->inode, 15058u);
  EXPECT_EQ(m.at(77).begin()->major, 0xfeu);
  EXPECT_EQ(m.at(77).begin()->inode, 10954463u);
}

namespace {

void touch(const fs::path& p) { std::ofstream(p) << ""; }

// A child that creates a segment and its lock in `dir`, holds the lock and sleeps (as a Fast
// DDS participant does); the pid once the lock is held.
pid_t holder(const fs::path& dir, const std::string& id) {
  int ready[2];
  if (::pipe(ready) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    touch(dir / ("fastrtps_" + id));
    const int fd = ::open((dir / ("fastrtps_" + id + "_el")).c_str(), O_RDWR | O_CREAT, 0644);
    ::flock(fd, LOCK_EX);
    (void)!::write(ready[1], "x", 1);
    for (int i = 0; i < 600; ++i) ::usleep(100000);  // at most 60 s
    ::_exit(0);
  }
  char c = 0;
  (void)!::read(ready[0], &c, 1);
  ::close(ready[0]);
  ::close(ready[1]);
  return pid;
}

}  // namespace

TEST(ShmCleanup, RemovesExactlyTheFilesOfTheDeadNode) {
  test::TempDir dir;
  const pid_t node = holder(dir.path, "0123456789abcdef");
  const pid_t stranger = holder(dir.path, "fedcba9876543210");  // alive, not ours
  ASSERT_GT(node, 0);
  ASSERT_GT(stranger, 0);
  // a zombie of some other program's crashed participant: unheld, never ours
  touch(dir.path / "fastrtps_aaaaaaaaaaaaaaaa");
  touch(dir.path / "fastrtps_aaaaaaaaaaaaaaaa_el");

  ShmOwnership shm(dir.str());
  shm.observe({node});
  EXPECT_EQ(shm.owned(node), std::vector<std::string>{"fastrtps_0123456789abcdef_el"});
  // while it lives nothing is removed
  EXPECT_TRUE(shm.clean(node).empty());
  EXPECT_TRUE(fs::exists(dir.path / "fastrtps_0123456789abcdef"));

  shm.observe({node});
  ::kill(node, SIGKILL);
  ::waitpid(node, nullptr, 0);
  const auto removed = shm.clean(node);
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el"}));
  EXPECT_FALSE(fs::exists(dir.path / "fastrtps_0123456789abcdef"));
  EXPECT_FALSE(fs::exists(dir.path / "fastrtps_0123456789abcdef_el"));
  // the stranger's live segment and the unheld foreign one stay
  for (const char* f : {"fastrtps_fedcba9876543210", "fastrtps_fedcba9876543210_el", "fastrtps_aaaaaaaaaaaaaaaa",
                        "fastrtps_aaaaaaaaaaaaaaaa_el"}) {
    EXPECT_TRUE(fs::exists(dir.path / f)) << f;
  }
  // a pid never observed owns nothing, alive or dead
  EXPECT_TRUE(shm.clean(stranger).empty());
  ::kill(stranger, SIGKILL);
  ::waitpid(stranger, nullptr, 0);
  EXPECT_TRUE(shm.clean(stranger).empty());
  EXPECT_TRUE(fs::exists(dir.path / "fastrtps_fedcba9876543210"));
}

TEST(ShmCleanup, AFileReplacedUnderTheSameNameIsNotRemoved) {
  test::TempDir dir;
  const pid_t node = holder(dir.path, "0123456789abcdef");
  ASSERT_GT(node, 0);
  ShmOwnership shm(dir.str());
  shm.observe({node});
  ::kill(node, SIGKILL);
  ::waitpid(node, nullptr, 0);
  // someone removed it and a new participant got the same name (a new inode)
  fs::remove(dir.path / "fastrtps_0123456789abcdef_el");
  touch(dir.path / "fastrtps_0123456789abcdef_el");
  EXPECT_TRUE(shm.clean(node).empty());
  EXPECT_TRUE(fs::exists(dir.path / "fastrtps_0123456789abcdef"));
}
