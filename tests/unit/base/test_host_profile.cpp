#include "core/base/host_profile.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "tests/unit/test_support.hpp"

using namespace doblab;

namespace {

// The text between the first `open` and the next `close`; "" when absent.
std::string between(const std::string& s, const std::string& open, const std::string& close, std::size_t from = 0) {
  const auto a = s.find(open, from);
  if (a == std::string::npos) return "";
  const auto b = s.find(close, a + open.size());
  if (b == std::string::npos) return "";
  return s.substr(a + open.size(), b - a - open.size());
}

std::vector<std::string> addresses(const std::string& s) {
  std::vector<std::string> out;
  const std::regex re("<address>([^<]*)</address>");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it) out.push_back((*it)[1]);
  return out;
}

std::string squeeze(const std::string& s) { return std::regex_replace(s, std::regex("\\s+"), ""); }

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

const HostProfile kControlHost{"198.51.100.2", {"198.51.100.1", "198.51.100.3"}, false, ""};

}  // namespace

TEST(HostProfile, BindsTheParticipantToThisHostsAddressOnly) {
  const std::string x = host_profile_xml(kControlHost);
  EXPECT_EQ(count(x, "<participant profile_name=\"doblab_participant\">"), 1u);
  EXPECT_EQ(addresses(between(x, "<interfaceWhiteList>", "</interfaceWhiteList>")),
            std::vector<std::string>{"198.51.100.2"});
  EXPECT_EQ(addresses(between(x, "<defaultUnicastLocatorList>", "</defaultUnicastLocatorList>")),
            std::vector<std::string>{"198.51.100.2"});
  EXPECT_EQ(addresses(between(x, "<metatrafficUnicastLocatorList>", "</metatrafficUnicastLocatorList>")),
            std::vector<std::string>{"198.51.100.2"});
  EXPECT_NE(x.find("<useBuiltinTransports>false</useBuiltinTransports>"), std::string::npos);
}

TEST(HostProfile, InitialPeersAreSelfThenEachPeerOnceWithAtLeastSixteenParticipantIds) {
  HostProfile p = kControlHost;
  p.peers.push_back("198.51.100.1");  // duplicate
  p.peers.push_back("198.51.100.2");  // self again
  const std::string x = host_profile_xml(p);
  EXPECT_EQ(addresses(between(x, "<initialPeersList>", "</initialPeersList>")),
            (std::vector<std::string>{"198.51.100.2", "198.51.100.1", "198.51.100.3"}));
  EXPECT_EQ(between(x, "<maxInitialPeersRange>", "</maxInitialPeersRange>"), std::to_string(kMaxInitialPeersRange));
  EXPECT_GE(kMaxInitialPeersRange, 16);
}

TEST(HostProfile, NoMulticastAndTheLoopbackProfilesAnnouncementTiming) {
  const std::string x = host_profile_xml(kControlHost);
  EXPECT_NE(x.find("<avoid_builtin_multicast>true</avoid_builtin_multicast>"), std::string::npos);
  EXPECT_EQ(x.find("MulticastLocatorList"), std::string::npos);
  const std::string loopback = test::read_text(std::string(DOBLAB_SOURCE_DIR) + "/config/dds/loopback.xml");
  const std::string want = squeeze(between(loopback, "<discovery_config>", "</discovery_config>"));
  ASSERT_NE(want.find("<count>10</count>"), std::string::npos) << want;
  ASSERT_NE(want.find("<leaseDuration>"), std::string::npos) << want;
  EXPECT_EQ(squeeze(between(x, "<discovery_config>", "</discovery_config>")), want);
}

TEST(HostProfile, SharedMemoryForNodesOfOneHostUnlessUdpOnly) {
  const std::string both = host_profile_xml(kControlHost);
  EXPECT_EQ(count(both, "<type>SHM</type>"), 1u);
  EXPECT_EQ(count(both, "<type>UDPv4</type>"), 1u);
  EXPECT_EQ(squeeze(between(both, "<userTransports>", "</userTransports>")),
            "<transport_id>doblab_shm</transport_id><transport_id>doblab_udp_host</transport_id>");
  HostProfile p = kControlHost;
  p.udp_only = true;
  const std::string udp = host_profile_xml(p);
  EXPECT_EQ(count(udp, "SHM"), 0u);
  EXPECT_EQ(count(udp, "doblab_shm"), 0u);
  EXPECT_EQ(squeeze(between(udp, "<userTransports>", "</userTransports>")),
            "<transport_id>doblab_udp_host</transport_id>");
}

// --discovery-server: a SUPER_CLIENT of server 0 at ADDR:PORT, no peer list, still bound to self.
TEST(HostProfile, ADiscoveryServerReplacesThePeerList) {
  HostProfile p{"198.51.100.2", {}, true, "198.51.100.1:12000"};
  const std::string x = host_profile_xml(p);
  EXPECT_EQ(x.find("initialPeersList"), std::string::npos);
  EXPECT_NE(x.find("<discoveryProtocol>SUPER_CLIENT</discoveryProtocol>"), std::string::npos);
  const std::string server = between(x, "<RemoteServer prefix=\"44.53.00.5f.45.50.52.4f.53.49.4d.41\">", "</RemoteServer>");
  EXPECT_EQ(squeeze(server), "<metatrafficUnicastLocatorList><locator><udpv4><address>198.51.100.1</address><port>12000</port>"
                             "</udpv4></locator></metatrafficUnicastLocatorList>");
  EXPECT_EQ(addresses(between(x, "<interfaceWhiteList>", "</interfaceWhiteList>")), std::vector<std::string>{"198.51.100.2"});
  EXPECT_EQ(count(x, "<discovery_config>"), 1u);  // one element: Fast DDS reads one
  p.discovery_server = "198.51.100.1";
  EXPECT_NE(host_profile_xml(p).find("<port>11811</port>"), std::string::npos);  // the default port
  for (const char* bad : {"198.51.100.1:0", "198.51.100.1:70000", "198.51.100.1:x", "server:11811"}) {
    p.discovery_server = bad;
    try {
      host_profile_xml(p);
      ADD_FAILURE() << bad;
    } catch (const HostProfileError& e) {
      EXPECT_NE(std::string(e.what()).find("--discovery-server"), std::string::npos) << e.what();
    }
  }
  // The server's own profile is bound to its address as the clients' are.
  const std::string server_xml = discovery_server_xml("198.51.100.1", 12000);
  EXPECT_NE(server_xml.find("<discoveryProtocol>SERVER</discoveryProtocol>"), std::string::npos);
  EXPECT_EQ(addresses(between(server_xml, "<interfaceWhiteList>", "</interfaceWhiteList>")),
            std::vector<std::string>{"198.51.100.1"});
}

TEST(HostProfile, AcceptsUnicastDottedQuads) {
  for (const char* ok : {"198.51.100.2", "1.2.3.4", "127.0.0.1", "223.255.255.254", "100.0.0.0"}) {
    EXPECT_NO_THROW(check_unicast_ipv4("--self", ok)) << ok;
  }
}

TEST(HostProfile, RejectsEverythingElseNamingTheOptionAndTheText) {
  for (const char* bad : {"", "198.51.100", "198.51.100.1.2", "256.1.1.1", "1.2.3.256", "01.2.3.4", "1.2.3.04",
                          "a.b.c.d", " 198.51.100.1", "198.51.100.1 ", "1..2.3", "-1.2.3.4", "1.2.3.4/24",
                          "1.2.3.4:7400", "0.0.0.0", "224.0.0.1", "239.255.0.1", "255.255.255.255", "1234.1.1.1",
                          "localhost", "::1"}) {
    try {
      check_unicast_ipv4("--peer", bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const HostProfileError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("--peer: ", 0), 0u) << what;
      EXPECT_NE(what.find(std::string("'") + bad + "'"), std::string::npos) << what;
    }
  }
  EXPECT_THROW(host_profile_xml({"198.51.100.2", {}, false, ""}), HostProfileError);
  EXPECT_THROW(host_profile_xml({"198.51.100.2", {"198.51.100.300"}, false, ""}), HostProfileError);
  EXPECT_THROW(host_profile_xml({"198.51.100", {"198.51.100.1"}, false, ""}), HostProfileError);
}

// The command: same text on stdout and in --out FILE; bad input exits 2 with a clear message.
TEST(ProfileCommand, WritesTheProfileAndRejectsBadAddressesWithExitTwo) {
  test::TempDir dir;
  const std::string file = dir.str() + "/host.xml";
  const auto wrote = test::run_command(test::doblab_bin() + " profile --self 198.51.100.2 --peer 198.51.100.1,198.51.100.3 --out " + file);
  ASSERT_EQ(wrote.exit_code, 0) << wrote.output;
  EXPECT_EQ(test::read_text(file), host_profile_xml(kControlHost));
  const auto printed = test::run_command(test::doblab_bin() + " profile --udp-only --self 198.51.100.2 --peer 198.51.100.1 2>/dev/null");
  ASSERT_EQ(printed.exit_code, 0) << printed.output;
  EXPECT_EQ(printed.output, host_profile_xml({"198.51.100.2", {"198.51.100.1"}, true, ""}));

  const auto bad = test::run_command(test::doblab_bin() + " profile --self 198.51.100.2 --peer 198.51.100.256");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--peer: expected a unicast IPv4 address"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("'198.51.100.256'"), std::string::npos) << bad.output;
  for (const char* args : {"--peer 198.51.100.1", "--self 198.51.100.2", "--self 198.51.100.2 --peer", "--self x --peer 198.51.100.1",
                           "--self 198.51.100.2 --peer 198.51.100.1 --bogus"}) {
    const auto r = test::run_command(test::doblab_bin() + " profile " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find("doblab profile: "), std::string::npos) << r.output;
  }
}
