#include "cli/bench/bench_dashboard.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

namespace doblab::bench {

nlohmann::json DashboardClientResult::json() const {
  return nlohmann::json{{"connected", connected}, {"bytes", bytes}, {"sample_messages", sample_messages},
                        {"ended", ended}, {"error", error}};
}

namespace {
// The port of "dashboard at http://127.0.0.1:PORT/" in the log, 0 if not there yet.
int port_in(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::string marker = "dashboard at http://127.0.0.1:";
  const auto at = text.find(marker);
  if (at == std::string::npos) return 0;
  return std::atoi(text.c_str() + at + marker.size());
}

std::int64_t count(const std::string& hay, const std::string& needle) {
  std::int64_t n = 0;
  for (auto at = hay.find(needle); at != std::string::npos; at = hay.find(needle, at + 1)) ++n;
  return n;
}
}  // namespace

DashboardClientResult watch_dashboard(const std::string& launcher_log, double timeout_s, const std::atomic<bool>& stop) {
  DashboardClientResult r;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int port = 0;
  while (!stop && std::chrono::steady_clock::now() < until && (port = port_in(launcher_log)) == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (port <= 0 || port > 65535) {
    r.error = "no dashboard URL in " + launcher_log;
    return r;
  }
  // The monitor binds once it has started: retry the connection for a while.
  int fd = -1;
  while (!stop && std::chrono::steady_clock::now() < until) {
    fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) break;
    ::close(fd);
    fd = -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (fd < 0) {
    r.error = "cannot connect to 127.0.0.1:" + std::to_string(port);
    return r;
  }
  r.connected = true;
  const std::string req = "GET /api/live HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/event-stream\r\n\r\n";
  if (::send(fd, req.data(), req.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(req.size())) {
    r.error = "send failed";
    ::close(fd);
    return r;
  }
  std::string tail;  // the last bytes, so that a marker split between reads is still counted
  char buf[65536];
  while (!stop && std::chrono::steady_clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    r.bytes += n;
    std::string chunk = tail + std::string(buf, static_cast<std::size_t>(n));
    r.sample_messages += count(chunk, "event: samples\n") - count(tail, "event: samples\n");
    if (chunk.find("event: end\n") != std::string::npos) r.ended = true;
    tail = chunk.size() > 32 ? chunk.substr(chunk.size() - 32) : chunk;
  }
  ::close(fd);
  return r;
}

}  // namespace doblab::bench
