// Two "hosts" as network namespaces that this test creates and removes (docs/design.md §4): the plant
// runs on one, the controller and the monitor on the other, joined by a veth pair with
// documentation addresses (198.51.100.0/24). Each node runs on its own with a UDP-only profile
// bound to its host's address, so every loop sample crosses the veth link and no DDS traffic
// touches any other interface. The lockstep run must still equal `simulate` bit for bit. The host
// profiles are written by `doblab profile`.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <thread>

#include "tests/integration/run_support.hpp"

using namespace doblab::test;

namespace {

// A pair of namespaces joined by a veth pair; removed on destruction whatever happened.
struct TwoHosts {
  std::string ns_plant, ns_control, veth_plant, veth_control;
  std::string error;
  static constexpr const char* kPlantAddress = "198.51.100.1";
  static constexpr const char* kControlAddress = "198.51.100.2";

  TwoHosts() {
    const std::string id = std::to_string(::getpid() % 100000);
    ns_plant = "doblab" + id + "p";
    ns_control = "doblab" + id + "c";
    veth_plant = "dbv" + id + "p";
    veth_control = "dbv" + id + "c";
    const std::string& va = veth_plant;
    const std::string& vb = veth_control;
    const std::vector<std::string> steps{
        "ip netns add " + ns_plant,
        "ip netns add " + ns_control,
        "ip link add " + va + " type veth peer name " + vb,
        "ip link set " + va + " netns " + ns_plant,
        "ip link set " + vb + " netns " + ns_control,
        "ip -n " + ns_plant + " addr add " + kPlantAddress + "/24 dev " + va,
        "ip -n " + ns_control + " addr add " + kControlAddress + "/24 dev " + vb,
        "ip -n " + ns_plant + " link set " + va + " up",
        "ip -n " + ns_control + " link set " + vb + " up",
        "ip -n " + ns_plant + " link set lo up",
        "ip -n " + ns_control + " link set lo up",
    };
    for (const auto& s : steps) {
      const auto r = run_command("timeout 10 " + s);
      if (r.exit_code != 0) {
        error = s + ": " + r.output;
        return;
      }
    }
  }
  ~TwoHosts() {
    // Deleting a namespace removes its end of the veth pair, and with it the other end.
    run_command("timeout 10 ip netns del " + ns_plant);
    run_command("timeout 10 ip netns del " + ns_control);
  }
};

// The host profile as a user makes it: `doblab profile --self SELF --peer PEER [--udp-only] --out FILE`.
void write_host_profile(const std::string& self, const std::string& peer, bool udp_only, const std::string& file) {
  const auto r = run_command(doblab_bin() + " profile --self " + self + " --peer " + peer + (udp_only ? " --udp-only" : "") +
                             " --out " + file);
  ASSERT_EQ(r.exit_code, 0) << r.output;
}


}  // namespace

TEST(MultiHost, PlantAndControllerOnTwoNamespacedHostsMatchSimulate) {
  if (::geteuid() != 0 || run_command("command -v ip").exit_code != 0) GTEST_SKIP() << "needs root and iproute2";
  TwoHosts hosts;
  if (!hosts.error.empty()) GTEST_SKIP() << "cannot create network namespaces here: " << hosts.error;
  TempDir dir;
  const std::string plant_xml = dir.str() + "/plant-host.xml", control_xml = dir.str() + "/control-host.xml";
  // UDP only: the plant's host must not reach the controller's over shared memory.
  write_host_profile(TwoHosts::kPlantAddress, TwoHosts::kControlAddress, true, plant_xml);
  write_host_profile(TwoHosts::kControlAddress, TwoHosts::kPlantAddress, true, control_xml);
  const std::string config = paper("fig6_regulation.yaml");
  const std::string common = " --config " + config + " --match-timeout 20 --set duration=0.3 --set network.domain=" +
                             std::to_string(160 + ::getpid() % 10);
  auto on = [&](const std::string& ns, const std::string& node, const std::string& xml, const std::string& extra) {
    return "timeout -k 5 120 ip netns exec " + ns + " " + bin(node) + common + " --set network.profile=" + xml + extra;
  };
  CommandResult plant, controller, monitor;
  std::thread tm([&] { monitor = run_command(on(hosts.ns_control, "doblab-monitor", control_xml, " --out " + dir.str() + "/run")); });
  std::thread tc([&] { controller = run_command(on(hosts.ns_control, "doblab-controller", control_xml, "")); });
  std::thread tp([&] { plant = run_command(on(hosts.ns_plant, "doblab-plant", plant_xml, "")); });
  tp.join();
  tc.join();
  tm.join();
  ASSERT_EQ(plant.exit_code, 0) << plant.output;
  ASSERT_EQ(controller.exit_code, 0) << controller.output;
  ASSERT_EQ(monitor.exit_code, 0) << monitor.output;
  const auto sim = run_command(doblab_bin() + " simulate " + config + " --set duration=0.3 --out " + dir.str() + "/sim");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const std::string a = read_text(dir.str() + "/sim/trajectory.csv"), b = read_text(dir.str() + "/run/trajectory.csv");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "the two-host lockstep run differs from simulate";
  // The loop really crossed the veth link: the controller's host received at least one packet
  // per state sample (3000), plus discovery and telemetry.
  const auto stats = run_command("ip -n " + hosts.ns_control + " -s -o link show " + hosts.veth_control);
  const auto rx = stats.output.find("RX:");
  ASSERT_NE(rx, std::string::npos) << stats.output;
  std::stringstream fields(stats.output.substr(stats.output.find("\\", rx) + 1));
  long long bytes = 0, packets = 0;
  fields >> bytes >> packets;
  EXPECT_GE(packets, 3000) << stats.output;
}

// A profile from `doblab profile` bound to the loopback address loads into Fast DDS and carries the
// loop, with and without shared memory, without namespaces (so without root): lockstep == simulate.
TEST(MultiHost, DoblabProfileOnLoopbackCarriesTheLoopWithAndWithoutSharedMemory) {
  TempDir dir;
  const std::string config = paper("fig6_regulation.yaml");
  const auto sim = run_command(doblab_bin() + " simulate " + config + " --set duration=0.05 --out " + dir.str() + "/sim");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const std::string want = read_text(dir.str() + "/sim/trajectory.csv");
  ASSERT_FALSE(want.empty());
  for (const bool udp_only : {true, false}) {
    const std::string xml = dir.str() + (udp_only ? "/udp.xml" : "/udp-shm.xml");
    write_host_profile("127.0.0.1", "127.0.0.1", udp_only, xml);
    const std::string out = dir.str() + (udp_only ? "/run-udp" : "/run-udp-shm");
    const auto run = run_command("timeout -k 10 120 " + doblab_bin() + " run " + config +
                                 " --set duration=0.05 --set network.domain=" + std::to_string(160 + ::getpid() % 10) +
                                 " --set network.profile=" + xml + " --out " + out);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_TRUE(read_text(out + "/trajectory.csv") == want) << (udp_only ? "UDP only" : "UDP + SHM");
  }
}
