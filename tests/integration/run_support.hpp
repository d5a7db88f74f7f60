// Helpers shared by the multi-process tests: a test domain from the dedicated range under an
// exclusive lock, bounded `doblab run`/`simulate` calls, and trajectory comparison.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "tests/unit/test_support.hpp"

namespace doblab::test {

// DDS domains 200–231 are reserved for tests (user configs default to 0): each test takes a
// free one under an exclusive flock on /tmp/doblab-test-domain-N.lock, so parallel test runs
// on one machine never share a domain. Released when the object goes. DOBLAB_TEST_DOMAINS=A-B
// narrows the range (a developer's own block of domain ids).
class TestDomain {
 public:
  static constexpr int kFirst = 200, kCount = 32;
  TestDomain() {
    int kFirst = TestDomain::kFirst, kCount = TestDomain::kCount;
    if (const char* r = std::getenv("DOBLAB_TEST_DOMAINS")) {
      int a = -1, b = -1;
      if (std::sscanf(r, "%d-%d", &a, &b) == 2 && 0 <= a && a <= b && b <= 232) {
        kFirst = a;
        kCount = b - a + 1;
      }
    }
    id_ = kFirst;
    const int start = static_cast<int>(::getpid() % kCount);
    for (int i = 0; i < kCount * 20 && fd_ < 0; ++i) {
      const int d = kFirst + (start + i) % kCount;
      const std::string path = "/tmp/doblab-test-domain-" + std::to_string(d) + ".lock";
      const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0) {
        fd_ = fd;
        id_ = d;
      } else {
        if (fd >= 0) ::close(fd);
        if ((i + 1) % kCount == 0) std::this_thread::sleep_for(std::chrono::milliseconds(500));
      }
    }
    if (fd_ < 0) ADD_FAILURE() << "no free test domain in " << kFirst << "-" << kFirst + kCount - 1;
  }
  ~TestDomain() {
    if (fd_ >= 0) ::close(fd_);
  }
  TestDomain(const TestDomain&) = delete;
  TestDomain& operator=(const TestDomain&) = delete;
  int id() const { return id_; }
  operator int() const { return id_; }

 private:
  int fd_ = -1;
  int id_ = kFirst;
};

inline std::string bin(const std::string& name) { return std::string(DOBLAB_BIN_DIR) + "/" + name; }
inline std::string fig6() { return paper("fig6_regulation.yaml"); }

// `doblab run`, bounded by coreutils timeout (SIGTERM, then SIGKILL 10 s later).
inline CommandResult doblab_run(const std::string& config, const std::string& out, int domain,
                                const std::string& extra = "", int seconds = 240) {
  return run_command("timeout -k 10 " + std::to_string(seconds) + " " + doblab_bin() + " run " + config + " --out " +
                     out + " --set network.domain=" + std::to_string(domain) + " " + extra);
}

inline CommandResult doblab_simulate(const std::string& config, const std::string& out, const std::string& extra = "") {
  return run_command(doblab_bin() + " simulate " + config + " --out " + out + " " + extra);
}

inline nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_text(path)); }

// No process of ours is left: nothing on the machine still runs with this test's domain.
inline void expect_nothing_left(int domain) {
  const auto r = run_command("pgrep -f 'network.domain=" + std::to_string(domain) + "( |$)'");
  EXPECT_NE(r.exit_code, 0) << "left running:\n" << r.output;
}

// The pid of the first process whose command line matches `pattern` (pgrep -f), polled for up
// to 15 s; empty if none appeared.
inline std::string wait_for_pid(const std::string& pattern) {
  for (int i = 0; i < 300; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto r = run_command("pgrep -f '" + pattern + "'");
    if (r.exit_code == 0) return r.output.substr(0, r.output.find('\n'));
  }
  return {};
}

inline void expect_same_trajectory(const std::string& a, const std::string& b) {
  const std::string ta = read_text(a), tb = read_text(b);
  ASSERT_FALSE(ta.empty());
  EXPECT_EQ(ta.size(), tb.size());
  EXPECT_TRUE(ta == tb) << a << " and " << b << " differ";
}

}  // namespace doblab::test
