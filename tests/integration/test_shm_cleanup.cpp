// The launcher cleans exactly its own nodes' Fast DDS shared memory: after a
// run in which the controller is SIGKILLed (--kill), the segment the controller held is gone,
// and an unheld segment of some other program (which `fastdds shm clean` would remove) stays.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "tests/integration/run_support.hpp"

using namespace doblab;
using namespace doblab::test;
namespace fs = std::filesystem;

namespace {

// The /dev/shm/fastrtps_*_el lock files on which `pid` holds a flock now (from /proc/locks).
std::set<std::string> held_locks(const std::string& pid) {
  std::set<std::string> out;
  const std::string locks = read_text("/proc/locks");
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fastrtps_", 0) != 0 || name.size() < 4 || name.substr(name.size() - 3) != "_el") continue;
    struct stat st {};
    if (::stat(e.path().c_str(), &st) != 0) continue;
    std::istringstream in(locks);
    for (std::string line; std::getline(in, line);) {
      std::istringstream f(line);
      std::string id, type, mode, rw, p, dev;
      if (!(f >> id >> type >> mode >> rw >> p >> dev) || type != "FLOCK" || p != pid) continue;
      if (dev.substr(dev.rfind(':') + 1) == std::to_string(st.st_ino)) out.insert(name);
    }
  }
  return out;
}

}  // namespace

TEST(ShmCleanup, AKilledNodesSegmentIsRemovedAndAStrangersIsKept) {
  if (!fs::is_directory("/dev/shm")) GTEST_SKIP() << "no /dev/shm";
  TempDir run_dir;
  const TestDomain domain;
  // A stranger's zombie segment: named like Fast DDS's, its lock unheld.
  std::mt19937_64 rng(std::random_device{}());
  std::string id;
  for (int i = 0; i < 16; ++i) id += "0123456789abcdefghijklmnopqrstuvwxyz"[rng() % 36];
  const std::string stranger = "/dev/shm/fastrtps_" + id;
  std::ofstream(stranger) << "not ours";
  std::ofstream(stranger + "_el") << "";

  // Watch the controller while it lives: the lock files it holds are its own segments.
  std::atomic<bool> done{false};
  std::set<std::string> controller_locks;
  std::thread watch([&] {
    const std::string pattern = "doblab-controller.*network.domain=" + std::to_string(domain.id()) + "( |$)";
    for (int i = 0; i < 600 && !done; ++i) {  // ≤ 30 s
      const auto r = run_command("pgrep -f '" + pattern + "'");
      if (r.exit_code == 0) {
        for (const auto& l : held_locks(r.output.substr(0, r.output.find('\n')))) controller_locks.insert(l);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  const auto run = doblab_run(fig6(), run_dir.str(), domain, "--set duration=2 --kill controller@1.5", 120);
  done = true;
  watch.join();
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_FALSE(controller_locks.empty()) << "the controller held no shared-memory lock while it ran";
  for (const auto& l : controller_locks) {
    const std::string seg = l.substr(0, l.size() - 3);
    EXPECT_FALSE(fs::exists("/dev/shm/" + l)) << l << " left behind";
    EXPECT_FALSE(fs::exists("/dev/shm/" + seg)) << seg << " left behind";
    EXPECT_NE(run.output.find(seg), std::string::npos) << run.output;
  }
  EXPECT_NE(run.output.find("shared-memory files left by doblab-controller"), std::string::npos) << run.output;
  EXPECT_TRUE(fs::exists(stranger)) << "a stranger's segment was removed";
  EXPECT_TRUE(fs::exists(stranger + "_el"));
  fs::remove(stranger);
  fs::remove(stranger + "_el");
  expect_nothing_left(domain);
}
