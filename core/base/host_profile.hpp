// A Fast DDS XML host profile for running doblab's nodes across real hosts or containers
// (docs/design.md §10): participant profile `doblab_participant`, UDPv4 bound to this host's address
// (interface whitelist and unicast locators), discovery by unicast to the initial peers, no
// multicast, the discovery timing of config/dds/loopback.xml; optionally shared memory
// for the nodes on the same host. Text only: core has no DDS include.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace doblab {

struct HostProfileError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct HostProfile {
  std::string self;                // this host's IPv4 address
  std::vector<std::string> peers;  // the other hosts' IPv4 addresses
  bool udp_only = false;           // false: UDPv4 + shared memory (nodes on one host use SHM)
};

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
