// "[ADDR:]PORT" of an HTTP listener (the dashboard, the monitor's --http): ADDR defaults to
// 127.0.0.1 (loopback only unless asked), PORT an integer in [0, 65535] (0: any free port).
// DDS-free and header-only so that a node checks its option before it joins a session.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace doblab {

// (address, port); throws std::invalid_argument naming the text.
inline std::pair<std::string, int> parse_http_address(const std::string& text) {
  std::string addr = "127.0.0.1", port = text;
  const auto colon = text.rfind(':');
  if (colon != std::string::npos) {
    addr = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (addr.empty()) throw std::invalid_argument("'" + text + "': empty address before ':'");
    if (addr.size() > 2 && addr.front() == '[' && addr.back() == ']') addr = addr.substr(1, addr.size() - 2);  // [v6]:port
  }
  if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5) {
    throw std::invalid_argument("'" + text + "': expected [ADDR:]PORT with PORT an integer in [0, 65535]");
  }
  const int p = std::stoi(port);
  if (p > 65535) throw std::invalid_argument("'" + text + "': port " + port + " outside [0, 65535]");
  return {addr, p};
}

// Is `addr` (a name or a numeric address in any spelling inet_aton takes: 127.1, 0x7f000001,
// 2130706433) a loopback address: localhost, 127.0.0.0/8 or ::1 (brackets allowed)?
inline bool is_loopback_address(std::string addr) {
  if (addr.size() > 2 && addr.front() == '[' && addr.back() == ']') addr = addr.substr(1, addr.size() - 2);
  if (addr == "localhost") return true;
  in_addr v4{};
  if (::inet_aton(addr.c_str(), &v4) != 0) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  return ::inet_pton(AF_INET6, addr.c_str(), &v6) == 1 && IN6_IS_ADDR_LOOPBACK(&v6);
}

}  // namespace doblab
