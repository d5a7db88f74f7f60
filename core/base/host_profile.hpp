// A Fast DDS XML host profile for running doblab's nodes across real hosts or containers
// (docs/design.md §10): participant profile `doblab_participant`, UDPv4 bound to this host's address
// (interface whitelist and unicast locators), discovery by unicast to the initial peers, no
// multicast, the discovery timing of config/dds/loopback.xml; optionally shared memory
// for the nodes on the same host. Text only: core has no DDS include.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace doblab {

struct HostProfileError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct HostProfile {
  std::string self;                // this host's IPv4 address
  std::vector<std::string> peers;  // the other hosts' IPv4 addresses
  bool udp_only = false;           // false: UDPv4 + shared memory (nodes on one host use SHM)
  // "ADDR:PORT": discover through this Fast DDS Discovery Server (`doblab discovery-server`,
  // Fast DDS's fast-discovery-server) instead of a peer list; "" = the peers above.
  std::string discovery_server;
};

// The Discovery Server's fixed GUID prefix (fast-discovery-server -i 0) and default port.
inline constexpr const char* kDiscoveryServerPrefix = "44.53.00.5f.45.50.52.4f.53.49.4d.41";
inline constexpr int kDiscoveryServerPort = 11811;

// "ADDR:PORT" (or "ADDR": the default port) checked; HostProfileError names `what`.
std::pair<std::string, int> parse_server_address(const std::string& what, const std::string& text);

// The Discovery Server's own profile (fast-discovery-server -x): server 0 on ADDR:PORT, UDPv4
// bound to ADDR as the clients' profiles are (a server listening on every interface would answer
// a client of its own host through the loopback interface, which that client's interface
// whitelist does not receive on).
std::string discovery_server_xml(const std::string& addr, int port);

// Initial peers are given without ports, so Fast DDS probes the unicast discovery ports of
// participant ids 0..N-1 on each peer: N must cover every participant of a host (three nodes, a
// launcher, a dashboard, other sessions...), and the default of 4 does not. 32 as loopback.xml.
inline constexpr int kMaxInitialPeersRange = 32;

// Throws HostProfileError unless `text` is a unicast IPv4 dotted quad (four decimal octets 0..255,
// no leading zeros, not 0.0.0.0, not multicast 224–239.x, not 255.255.255.255). `what` names the
// option in the message.
void check_unicast_ipv4(const std::string& what, const std::string& text);

// The XML text. Validates every address; the initial peers are self then the peers, each once.
std::string host_profile_xml(const HostProfile& p);

}  // namespace doblab
