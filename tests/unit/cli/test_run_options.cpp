// `doblab run` refuses bad options before anything starts, naming what the user wrote: a --kill
// shortcut that the fault timeline rejects is named as that --kill (not as the --set it becomes),
// a trailing comma in --nodes, and C1 control characters in a string of the scenario.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/unit/test_support.hpp"

using namespace doblab::test;

TEST(RunOptions, BadKillNodesAndControlTextExitTwoNamingWhatWasWritten) {
  TempDir d;
  const std::string run = doblab_bin() + " run " + paper("fig6_regulation.yaml") + " --out " + d.str() + "/out ";

  // The second crash of a controller that is already down: the timeline refuses it.
  auto r = run_command(run + "--kill controller@0.004 --kill controller@0.006");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--kill controller@0.006: expected a time when the controller is running"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("--set faults"), std::string::npos) << r.output;

  r = run_command(run + "--nodes plant,controller,");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--nodes: a trailing comma in 'plant,controller,'"), std::string::npos) << r.output;

  // CSI (U+009B) written as a YAML escape in `about`: a terminal control, not text.
  const std::string cfg = d.str() + "/c1.yaml";
  std::ofstream(cfg) << ("name: c1\nabout: \"\\u009b31mred\"\nduration: 0.01\nsample_time: 1.0e-4\n"
                  "plant: {inertia: 0.003, torque_constant: 0.25}\n"
                  "controller: {alpha: 1.0, nominal_torque_constant: 0.25, dob: {bandwidth: 1000.0}, pd: {kp: 1000.0, kd: 25.0}}\n");
  r = run_command(doblab_bin() + " simulate " + cfg + " --out " + d.str() + "/sim");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("c1.yaml:2: about: expected a non-empty string"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(d.path / "out"));
}

// --dashboard-linger is checked before anything starts: only with --dashboard, seconds in
// [0, 86400].
TEST(RunOptions, ADashboardLingerOutOfRangeOrAloneExitsTwo) {
  TempDir d;
  const std::string run = doblab_bin() + " run " + paper("fig6_regulation.yaml") + " --out " + d.str() + "/out ";
  auto r = run_command(run + "--dashboard-linger 5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--dashboard-linger needs --dashboard"), std::string::npos) << r.output;
  for (const std::string bad : {"-1", "1e9", "nan", "x"}) {
    r = run_command(run + "--dashboard 0 --dashboard-linger " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--dashboard-linger"), std::string::npos) << bad << ": " << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(d.path / "out"));
}

// A host profile written for another host (its --self is no address of this one) fails at once,
// naming the address, instead of waiting out the match timeout in silence: the command is
// bounded well below its 30 s match timeout.
TEST(RunOptions, AProfileForAnotherHostFailsAtOnceNamingTheAddress) {
  test::TempDir d;
  const std::string xml = d.str() + "/other.xml";
  ASSERT_EQ(test::run_command(test::doblab_bin() + " profile --self 198.51.100.77 --peer 198.51.100.78 --out " + xml).exit_code, 0);
  const auto r = test::run_command("timeout -k 5 20 " + test::doblab_bin() + " run " + test::kFig5 +
                                   " --set duration=0.01 --match-timeout 30 --set network.profile=" + xml + " --out " +
                                   d.str() + "/run");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("whitelist names 198.51.100.77, which is not an address of this host"), std::string::npos) << r.output;
}

// --dashboard PORT on a port another process listens on is refused before anything starts
// (the URL would show someone else's page).
TEST(RunOptions, ATakenDashboardPortIsRefusedAtOnce) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const std::string port = std::to_string(ntohs(addr.sin_port));
  test::TempDir d;
  const auto r = test::run_command("timeout -k 5 20 " + test::doblab_bin() + " run " + test::kFig5 +
                                   " --set duration=0.01 --dashboard " + port + " --out " + d.str() + "/run");
  ::close(fd);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("127.0.0.1:" + port + " is taken by another process"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("dashboard at"), std::string::npos) << r.output;
}
