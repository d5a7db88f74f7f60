// DashboardServer: the dashboard's HTTP server, read-only, event-driven on one thread of its own
// (standalone asio; the request head is parsed by dashboard/http_request.hpp):
//   GET /                  the page (embedded assets, assets.hpp)
//   GET /api/info          {"mode": "replay"|"live", "runs": N, "assets_bytes": …}
//   GET /api/run/I         replayed run I: {"meta", "series", "events", "stats", "prediction"}
//   GET /api/live          Server-Sent Events from a LiveFeed (events: meta, samples, event,
//                          stats, end); a client the feed drops (too slow) is disconnected.
// Any other method is 405. The listening socket is bound to options.address (127.0.0.1 by
// default); a port that is in use is an error, never silently shared (no SO_REUSEPORT).
// No client can hold the server: a connection costs a socket and a buffer, never a thread. A
// client has request_timeout_s from its connection (or from the end of its previous answer) to
// send a whole request head, else it is closed (idle and slowloris clients); a write that makes
// no progress for write_timeout_s ends its connection (a client that does not read: pipelining
// non-readers, a stalled live page); beyond max_connections a new connection is closed at once.
#pragma once

#include <atomic>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "core/base/http_address.hpp"
#include "dashboard/live_feed.hpp"

namespace doblab::dashboard {

struct ServerOptions {
  std::string address = "127.0.0.1";
  int port = 0;                 // 0: any free port
  int send_buffer_bytes = 0;    // SO_SNDBUF of client sockets; 0 = kernel default
  int write_timeout_s = 2;      // a write without progress for this long ends its connection
  int request_timeout_s = 2;    // to send a whole request head (from connecting, or the last answer)
  int max_requests = 100;       // per connection (keep-alive), then it is closed
  std::size_t max_connections = 512;
};

using doblab::parse_http_address;  // core/base/http_address.hpp

class DashboardServer {
 public:
  explicit DashboardServer(ServerOptions o = {});
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  void add_run(const nlohmann::json& run);  // replay payload (before start)
  void attach_feed(LiveFeed* feed);          // live (before start); the feed outlives the server

  // Binds and starts serving on a background thread; returns the bound port. Throws
  // std::runtime_error when the address cannot be bound.
  int start();
  void stop();
  std::string url() const;

 private:
  struct Io;  // the asio context, acceptor and connections (dashboard/server.cpp)
  void accept_next();

  ServerOptions o_;
  std::vector<std::shared_ptr<const std::string>> runs_;  // dumped payloads
  LiveFeed* feed_ = nullptr;
  std::unique_ptr<Io> io_;  // after what its connections refer to
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  int port_ = -1;
};

}  // namespace doblab::dashboard
