// DashboardServer: the dashboard's HTTP server (cpp-httplib), read-only, on its own threads:
//   GET /                  the page (embedded assets, assets.hpp)
//   GET /api/info          {"mode": "replay"|"live", "runs": N, "assets_bytes": …}
//   GET /api/run/I         replayed run I: {"meta", "series", "events", "stats", "prediction"}
//   GET /api/live          Server-Sent Events from a LiveFeed (events: meta, samples, event,
//                          stats, end); a client the feed drops (too slow) is disconnected.
// Any other method is 405. The listening socket is bound to options.address (127.0.0.1 by
// default); a port that is in use is an error, never silently shared (no SO_REUSEPORT).
#pragma once

#include <atomic>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "core/base/http_address.hpp"
#include "dashboard/live_feed.hpp"

namespace httplib {
class Server;
}

namespace doblab::dashboard {

struct ServerOptions {
  std::string address = "127.0.0.1";
  int port = 0;                 // 0: any free port
  int send_buffer_bytes = 0;    // SO_SNDBUF of client sockets; 0 = kernel default
  int write_timeout_s = 2;      // a client write blocked longer than this ends its connection
  std::size_t threads = 12;     // HTTP worker threads (each live client holds one)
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
  ServerOptions o_;
  std::unique_ptr<httplib::Server> svr_;
  std::vector<std::string> runs_;  // dumped payloads
  LiveFeed* feed_ = nullptr;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  int port_ = -1;
};

}  // namespace doblab::dashboard
