// doblab profile: writes the Fast DDS XML host profile (core/base/host_profile.hpp) that a node uses
// through `--set network.profile=FILE` when it runs on a real host or in a container.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/base/host_profile.hpp"
#include "launch/process.hpp"

namespace doblab::cli {

static const char* kProfileHelp =
    "usage: doblab profile --self ADDR (--peer ADDR [--peer ADDR]... | --discovery-server ADDR[:PORT])\n"
    "                      [--udp-only] [--out FILE]\n"
    "\n"
    "Writes a Fast DDS XML host profile (participant profile 'doblab_participant') for running\n"
    "nodes across hosts: UDPv4 bound to ADDR (interface whitelist, unicast locators), discovery by\n"
    "unicast to the initial peers (ADDR and every --peer; a --peer value may also be a\n"
    "comma-separated list), no multicast, short initial announcements. Shared memory carries the\n"
    "traffic between nodes of one host unless --udp-only (use it for containers). Addresses are\n"
    "IPv4 dotted quads. The profile goes to FILE, or to stdout without --out.\n"
    "--discovery-server ADDR[:PORT] (default port 11811) discovers through a Fast DDS Discovery\n"
    "Server instead (`doblab discovery-server`): no peer list, no multicast; every host needs only\n"
    "the server's address.\n"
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
    } else if (a == "--discovery-server") {
      p.discovery_server = value();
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
            << (p.discovery_server.empty() ? "" : ", discovery server " + p.discovery_server) << ")\n";
  return 0;
}

static const char* kServerHelp =
    "usage: doblab discovery-server [--listen ADDR[:PORT]]\n"
    "\n"
    "Runs Fast DDS's Discovery Server (fast-discovery-server, Debian's fastdds-tools) as server 0\n"
    "on ADDR:PORT (default 127.0.0.1:11811; give a host address for several hosts). Nodes whose\n"
    "profile comes from `doblab profile --self THEIR_ADDR --discovery-server ADDR:PORT` find each\n"
    "other through it: no peer lists, no multicast. It runs until Ctrl-C (README: several hosts).\n";

namespace {
std::atomic<int> g_server_signal{0};
void on_server_signal(int sig) { g_server_signal = sig; }

// fast-discovery-server on PATH, or "".
std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}
}  // namespace

int cmd_discovery_server(const Args& args) {
  std::string listen = "127.0.0.1";
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "-h" || args[i] == "--help") {
      std::cout << kServerHelp;
      return 0;
    }
    if (args[i] != "--listen") throw UsageError("unknown option '" + args[i] + "' (see doblab discovery-server --help)");
    if (i + 1 >= args.size()) throw UsageError("--listen needs ADDR[:PORT]");
    listen = args[++i];
  }
  std::pair<std::string, int> at;
  std::string xml;
  try {
    at = parse_server_address("--listen", listen);
    xml = discovery_server_xml(at.first, at.second);
  } catch (const HostProfileError& e) {
    throw UsageError(e.what());
  }
  const std::string exe = find_on_path("fast-discovery-server");
  if (exe.empty()) {
    std::cerr << "doblab discovery-server: fast-discovery-server is not on PATH (install Debian's fastdds-tools)\n";
    return 1;
  }
  const std::string file = (std::filesystem::temp_directory_path() / ("doblab-discovery-server-" + std::to_string(::getpid()) + ".xml")).string();
  std::ofstream(file) << xml;
  std::cout << "doblab discovery-server: Fast DDS Discovery Server 0 on " << at.first << ":" << at.second
            << " (profiles: doblab profile --self ADDR --discovery-server " << at.first << ":" << at.second << ")" << std::endl;
  std::signal(SIGINT, on_server_signal);
  std::signal(SIGTERM, on_server_signal);
  const pid_t pid = spawn_process(exe, {"-x", file}, "", "");
  const ChildExit e = wait_child(pid, 1e9, 5.0, &g_server_signal);  // until it ends or we are told to stop
  std::filesystem::remove(file);
  if (e.interrupted) return 130;
  if (!e.ok()) std::cerr << "doblab discovery-server: fast-discovery-server ended: " << e.describe() << "\n";
  return e.ok() ? 0 : 1;
}

}  // namespace doblab::cli
