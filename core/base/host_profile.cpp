#include "core/base/host_profile.hpp"

#include <algorithm>
#include <sstream>

namespace doblab {

void check_unicast_ipv4(const std::string& what, const std::string& text) {
  auto fail = [&](const std::string& why) {
    throw HostProfileError(what + ": expected a unicast IPv4 address as a dotted quad (e.g. 198.51.100.2), got '" +
                           text + "'" + (why.empty() ? "" : " (" + why + ")"));
  };
  int octets[4] = {0, 0, 0, 0};
  std::size_t i = 0;
  for (int n = 0; n < 4; ++n) {
    if (n > 0) {
      if (i >= text.size() || text[i] != '.') fail("");
      ++i;
    }
    const std::size_t start = i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9' && i - start < 4) ++i;
    const std::size_t len = i - start;
    if (len == 0 || len > 3) fail("");
    if (len > 1 && text[start] == '0') fail("leading zero");
    octets[n] = std::stoi(text.substr(start, len));
    if (octets[n] > 255) fail("octet above 255");
  }
  if (i != text.size()) fail("");
  if (octets[0] == 0) fail("unspecified");
  if (octets[0] >= 224 && octets[0] <= 239) fail("multicast");
  if (octets[0] == 255) fail("broadcast");
}

std::pair<std::string, int> parse_server_address(const std::string& what, const std::string& text) {
  const auto colon = text.rfind(':');
  const std::string addr = colon == std::string::npos ? text : text.substr(0, colon);
  check_unicast_ipv4(what, addr);
  if (colon == std::string::npos) return {addr, kDiscoveryServerPort};
  const std::string port = text.substr(colon + 1);
  const bool digits = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
  const int n = digits ? std::stoi(port) : 0;
  if (n < 1 || n > 65535) throw HostProfileError(what + ": expected ADDR:PORT with PORT in [1, 65535], got '" + text + "'");
  return {addr, n};
}

namespace {
// What closes a participant's <rtps> and the file.
constexpr const char* kProfileEnd = "      </rtps>\n    </participant>\n  </profiles>\n</dds>\n";

std::string locator(const std::string& address, int port = 0) {
  return "<locator><udpv4><address>" + address + "</address>" + (port ? "<port>" + std::to_string(port) + "</port>" : "") +
         "</udpv4></locator>";
}

// With a Discovery Server, what goes into <discovery_config>: this participant a SUPER_CLIENT
// of it (it learns every participant of the domain, as doblab's session lobby needs); else "".
std::string server_discovery_xml(const HostProfile& p) {
  if (p.discovery_server.empty()) return "";
  const auto [addr, port] = parse_server_address("--discovery-server", p.discovery_server);
  std::ostringstream x;
  x << "            <discoveryProtocol>SUPER_CLIENT</discoveryProtocol>\n"
    << "            <discoveryServersList>\n"
    << "              <RemoteServer prefix=\"" << kDiscoveryServerPrefix << "\">\n"
    << "                <metatrafficUnicastLocatorList>" << locator(addr, port) << "</metatrafficUnicastLocatorList>\n"
    << "              </RemoteServer>\n"
    << "            </discoveryServersList>\n"
    << "            <clientAnnouncementPeriod><sec>0</sec><nanosec>250000000</nanosec></clientAnnouncementPeriod>\n";
  return x.str();
}
}  // namespace

std::string discovery_server_xml(const std::string& addr, int port) {
  check_unicast_ipv4("--listen", addr);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
    << "<!-- doblab's Fast DDS Discovery Server 0 on " << addr << ":" << port << ", written by `doblab discovery-server`. -->\n"
    << "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
    << "  <profiles>\n"
    << "    <transport_descriptors>\n"
    << "      <transport_descriptor>\n"
    << "        <transport_id>doblab_udp_server</transport_id>\n"
    << "        <type>UDPv4</type>\n"
    << "        <interfaceWhiteList><address>" << addr << "</address></interfaceWhiteList>\n"
    << "      </transport_descriptor>\n"
    << "    </transport_descriptors>\n"
    << "    <participant profile_name=\"doblab_discovery_server\" is_default_profile=\"true\">\n"
    << "      <rtps>\n"
    << "        <prefix>" << kDiscoveryServerPrefix << "</prefix>\n"
    << "        <useBuiltinTransports>false</useBuiltinTransports>\n"
    << "        <userTransports><transport_id>doblab_udp_server</transport_id></userTransports>\n"
    << "        <builtin>\n"
    << "          <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>\n"
    << "          <metatrafficUnicastLocatorList>" << locator(addr, port) << "</metatrafficUnicastLocatorList>\n"
    << "        </builtin>\n" << kProfileEnd;
  return x.str();
}

std::string host_profile_xml(const HostProfile& p) {
  check_unicast_ipv4("--self", p.self);
  if (p.peers.empty() && p.discovery_server.empty()) {
    throw HostProfileError("--peer: at least one peer address is needed (or --discovery-server ADDR:PORT)");
  }
  std::vector<std::string> initial{p.self};
  for (const auto& peer : p.peers) {
    check_unicast_ipv4("--peer", peer);
    if (std::find(initial.begin(), initial.end(), peer) == initial.end()) initial.push_back(peer);
  }
  std::ostringstream peers_text, peers_xml;
  for (std::size_t i = 1; i < initial.size(); ++i) peers_text << (i > 1 ? " " : "") << initial[i];
  for (const auto& a : initial) peers_xml << "\n            " << locator(a);

  std::ostringstream x;
  const bool server = !p.discovery_server.empty();
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
    << "<!-- doblab host profile (docs/design.md §10), written by `doblab profile`: this host " << p.self
    << (server ? ", discovery server " + p.discovery_server : ", peers " + peers_text.str()) << ".\n"
    << "     UDPv4 bound to " << p.self << " (interface whitelist)"
    << (p.udp_only ? " only" : " + shared memory between the nodes of this host") << ", "
    << (server ? "discovery through the Fast DDS Discovery Server (a SUPER_CLIENT of it, no peer list)"
               : "unicast discovery\n     with the initial peers (ports of participant ids 0.." +
                     std::to_string(kMaxInitialPeersRange - 1) + " on each)")
    << ", no multicast, short initial\n"
    << "     announcements, lease 1.5 s announced every 0.25 s (as config/dds/loopback.xml). -->\n"
    << "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
    << "  <profiles>\n"
    << "    <transport_descriptors>\n"
    << "      <transport_descriptor>\n"
    << "        <transport_id>doblab_udp_host</transport_id>\n"
    << "        <type>UDPv4</type>\n"
    << "        <maxInitialPeersRange>" << kMaxInitialPeersRange << "</maxInitialPeersRange>\n"
    << "        <interfaceWhiteList>\n"
    << "          <address>" << p.self << "</address>\n"
    << "        </interfaceWhiteList>\n"
    << "      </transport_descriptor>\n";
  if (!p.udp_only) {
    x << "      <transport_descriptor>\n"
      << "        <transport_id>doblab_shm</transport_id>\n"
      << "        <type>SHM</type>\n"
      << "        <maxInitialPeersRange>" << kMaxInitialPeersRange << "</maxInitialPeersRange>\n"
      << "      </transport_descriptor>\n";
  }
  x << "    </transport_descriptors>\n"
    << "\n"
    << "    <participant profile_name=\"doblab_participant\">\n"
    << "      <rtps>\n"
    << "        <useBuiltinTransports>false</useBuiltinTransports>\n"
    << "        <userTransports>\n";
  if (!p.udp_only) x << "          <transport_id>doblab_shm</transport_id>\n";
  x << "          <transport_id>doblab_udp_host</transport_id>\n"
    << "        </userTransports>\n"
    << "        <defaultUnicastLocatorList>\n"
    << "          " << locator(p.self) << "\n"
    << "        </defaultUnicastLocatorList>\n"
    << "        <builtin>\n"
    << "          <discovery_config>\n"
    << server_discovery_xml(p)
    << "            <initialAnnouncements>\n"
    << "              <count>10</count>\n"
    << "              <period><sec>0</sec><nanosec>20000000</nanosec></period>\n"
    << "            </initialAnnouncements>\n"
    << "            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>\n"
    << "            <leaseDuration><sec>1</sec><nanosec>500000000</nanosec></leaseDuration>\n"
    << "          </discovery_config>\n"
    << "          <avoid_builtin_multicast>true</avoid_builtin_multicast>\n"
    << "          <metatrafficUnicastLocatorList>\n"
    << "            " << locator(p.self) << "\n"
    << "          </metatrafficUnicastLocatorList>\n"
    << (p.discovery_server.empty() ? "          <initialPeersList>" + peers_xml.str() + "\n          </initialPeersList>\n" : "")
    << "        </builtin>\n" << kProfileEnd;
  return x.str();
}

}  // namespace doblab
