// Two "hosts" as network namespaces that this test creates and removes (docs/design.md §4): the plant
// runs on one, the controller and the monitor on the other, joined by a veth pair with
// documentation addresses (198.51.100.0/24). Each node runs on its own with a UDP-only profile
// bound to its host's address, so every loop sample crosses the veth link and no DDS traffic
// touches any other interface. The lockstep run must still equal `simulate` bit for bit. The host
// profiles are written by `doblab profile`.
#include <gtest/gtest.h>

#include <filesystem>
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

// Three hosts (plant, controller, monitor) on one switch: a bridge in a fourth namespace, a veth
// pair from each host to it; removed on destruction whatever happened.
struct SwitchedHosts {
  std::string ns_switch;
  std::vector<std::string> ns;  // plant, controller, monitor
  std::vector<std::string> address{"198.51.100.1", "198.51.100.2", "198.51.100.3"};
  std::string error;

  SwitchedHosts() {
    const std::string id = std::to_string(::getpid() % 100000);
    ns_switch = "doblab" + id + "s";
    std::vector<std::string> steps{"ip netns add " + ns_switch, "ip -n " + ns_switch + " link add br0 type bridge",
                                   "ip -n " + ns_switch + " link set br0 up"};
    for (std::size_t i = 0; i < address.size(); ++i) {
      const std::string n = "doblab" + id + "h" + std::to_string(i), host = "dbh" + id + std::to_string(i),
                        port = "dbs" + id + std::to_string(i);
      ns.push_back(n);
      for (const std::string& st : {"ip netns add " + n, "ip link add " + host + " type veth peer name " + port,
                                    "ip link set " + host + " netns " + n, "ip link set " + port + " netns " + ns_switch,
                                    "ip -n " + ns_switch + " link set " + port + " master br0",
                                    "ip -n " + ns_switch + " link set " + port + " up",
                                    "ip -n " + n + " addr add " + address[i] + "/24 dev " + host,
                                    "ip -n " + n + " link set " + host + " up", "ip -n " + n + " link set lo up"}) {
        steps.push_back(st);
      }
    }
    for (const auto& st : steps) {
      const auto r = run_command("timeout 10 " + st);
      if (r.exit_code != 0) {
        error = st + ": " + r.output;
        return;
      }
    }
  }
  ~SwitchedHosts() {
    for (const auto& n : ns) run_command("timeout 10 ip netns del " + n);
    run_command("timeout 10 ip netns del " + ns_switch);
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

// Discovery through the Fast DDS Discovery Server: plant, controller and monitor on three hosts
// (namespaces on one switch), each profile naming only its own address and the server's
// (`doblab profile --discovery-server`, no peer list, no multicast); the server is
// `doblab discovery-server` on the plant's host. Lockstep equals simulate; without the server the
// nodes do not find each other (so the server is what they discover through).
TEST(MultiHost, ThreeHostsThroughADiscoveryServerMatchSimulate) {
  if (::geteuid() != 0 || run_command("command -v ip").exit_code != 0) GTEST_SKIP() << "needs root and iproute2";
  if (run_command("command -v fast-discovery-server").exit_code != 0) GTEST_SKIP() << "needs fastdds-tools";
  SwitchedHosts hosts;
  if (!hosts.error.empty()) GTEST_SKIP() << "cannot create network namespaces and a bridge here: " << hosts.error;
  TempDir dir;
  const std::string server = hosts.address[0] + ":11811";
  std::vector<std::string> xml;
  for (std::size_t i = 0; i < 3; ++i) {
    xml.push_back(dir.str() + "/host" + std::to_string(i) + ".xml");
    const auto r = run_command(doblab_bin() + " profile --self " + hosts.address[i] + " --discovery-server " + server +
                               " --udp-only --out " + xml.back());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(read_text(xml.back()).find("initialPeersList"), std::string::npos);  // no peer list
  }
  const std::string config = paper("fig6_regulation.yaml");
  const std::string common = " --config " + config + " --set duration=0.3 --set network.domain=" + std::to_string(170 + ::getpid() % 10);
  auto on = [&](std::size_t host, const std::string& node, const std::string& extra) {
    return "timeout -k 5 120 ip netns exec " + hosts.ns[host] + " " + bin(node) + common + " --set network.profile=" + xml[host] + extra;
  };
  auto run_nodes = [&](const std::string& timeout) {
    std::vector<CommandResult> r(3);
    std::thread tm([&] { r[2] = run_command(on(2, "doblab-monitor", " --match-timeout " + timeout + " --out " + dir.str() + "/run")); });
    std::thread tc([&] { r[1] = run_command(on(1, "doblab-controller", " --match-timeout " + timeout)); });
    std::thread tp([&] { r[0] = run_command(on(0, "doblab-plant", " --match-timeout " + timeout)); });
    tp.join();
    tc.join();
    tm.join();
    return r;
  };
  {  // no server: nobody is found
    const auto r = run_nodes("3");
    EXPECT_EQ(r[0].exit_code, 3) << r[0].output;
    EXPECT_NE(r[0].output.find("nobody else was seen"), std::string::npos) << r[0].output;
  }
  std::filesystem::remove_all(dir.str() + "/run");
  const std::string server_log = dir.str() + "/server.log";
  const auto start = run_command("ip netns exec " + hosts.ns[0] + " timeout -k 5 120 " + doblab_bin() + " discovery-server --listen " +
                                 server + " > " + server_log + " 2>&1 & echo $!");
  const std::string pid = start.output.substr(0, start.output.find_first_of(" \n"));
  ASSERT_FALSE(pid.empty()) << start.output;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto r = run_nodes("20");
  run_command("kill " + pid);  // the `timeout` we started, and with it the server
  ASSERT_EQ(r[0].exit_code, 0) << r[0].output << read_text(server_log);
  ASSERT_EQ(r[1].exit_code, 0) << r[1].output;
  ASSERT_EQ(r[2].exit_code, 0) << r[2].output;
  EXPECT_NE(read_text(server_log).find("Server is running"), std::string::npos) << read_text(server_log);
  const auto sim = run_command(doblab_bin() + " simulate " + config + " --set duration=0.3 --out " + dir.str() + "/sim");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const std::string a = read_text(dir.str() + "/sim/trajectory.csv"), b = read_text(dir.str() + "/run/trajectory.csv");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "the discovery-server lockstep run differs from simulate";
}
