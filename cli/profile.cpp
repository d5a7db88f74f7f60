// doblab profile: writes the Fast DDS XML host profile (core/base/host_profile.hpp) that a node uses
// through `--set network.profile=FILE` when it runs on a real host or in a container.
#include <fstream>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/base/host_profile.hpp"

namespace doblab::cli {

static const char* kProfileHelp =
    "usage: doblab profile --self ADDR --peer ADDR [--peer ADDR]... [--udp-only] [--out FILE]\n"
    "\n"
    "Writes a Fast DDS XML host profile (participant profile 'doblab_participant') for running\n"
    "nodes across hosts: UDPv4 bound to ADDR (interface whitelist, unicast locators), discovery by\n"
    "unicast to the initial peers (ADDR and every --peer; a --peer value may also be a\n"
    "comma-separated list), no multicast, short initial announcements. Shared memory carries the\n"
    "traffic between nodes of one host unless --udp-only (use it for containers). Addresses are\n"
    "IPv4 dotted quads. The profile goes to FILE, or to stdout without --out.\n"
    "\n"
    "example: plant on host A (198.51.100.1), controller and monitor on host B (198.51.100.2):\n"
    "  A$ doblab profile --self 198.51.100.1 --peer 198.51.100.2 --out host.xml\n"
    "  A$ doblab-plant --config SCENARIO --set network.profile=host.xml\n";

int cmd_profile(const Args& args) {
  HostProfile p;
  bool have_self = false;
  std::string out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) throw UsageError(a + " needs a value");
      return args[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kProfileHelp;
      return 0;
    } else if (a == "--self") {
      if (have_self) throw UsageError("--self given twice");
      p.self = value();
      have_self = true;
    } else if (a == "--peer") {
      const std::string list = value();
      std::size_t start = 0;
      while (true) {
        const std::size_t comma = list.find(',', start);
        p.peers.push_back(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    } else if (a == "--udp-only") {
      p.udp_only = true;
    } else if (a == "--out") {
      out = value();
      if (out.empty()) throw UsageError("--out needs a file name");
    } else {
      throw UsageError("unknown option '" + a + "'");
    }
  }
  if (!have_self) throw UsageError("--self ADDR is required");
  std::string xml;
  try {
    xml = host_profile_xml(p);
  } catch (const HostProfileError& e) {
    throw UsageError(e.what());
  }
  if (out.empty()) {
    std::cout << xml;
    return 0;
  }
  std::ofstream f(out);
  f << xml;
  f.close();
  if (!f) {
    std::cerr << "doblab profile: error: cannot write " << out << "\n";
    return 1;
  }
  std::cerr << "doblab profile: wrote " << out << " (self " << p.self << ", " << (p.udp_only ? "UDPv4 only" : "UDPv4 + SHM")
            << ")\n";
  return 0;
}

}  // namespace doblab::cli
