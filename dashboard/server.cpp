#include "dashboard/server.hpp"
#include "core/base/thread_name.hpp"

#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <stdexcept>

#include "core/base/http_address.hpp"
#include "dashboard/assets.hpp"

namespace doblab::dashboard {

using nlohmann::json;

namespace {
constexpr std::size_t kMaxBodyBytes = 64 * 1024, kMaxHeaders = 100;
}  // namespace

DashboardServer::DashboardServer(ServerOptions o) : o_(std::move(o)), svr_(std::make_unique<httplib::Server>()) {}

DashboardServer::~DashboardServer() { stop(); }

void DashboardServer::add_run(const json& run) { runs_.push_back(run.dump()); }

void DashboardServer::attach_feed(LiveFeed* feed) { feed_ = feed; }

int DashboardServer::start() {
  httplib::Server& s = *svr_;
  const std::size_t threads = o_.threads;
  s.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  const int sndbuf = o_.send_buffer_bytes;
  s.set_socket_options([sndbuf](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    if (sndbuf > 0) setsockopt(sock, SOL_SOCKET, SO_SNDBUF, &sndbuf, sizeof(sndbuf));  // inherited by accepted sockets
  });
  s.set_write_timeout(o_.write_timeout_s, 0);
  s.set_read_timeout(2, 0);       // an idle or slow client holds a worker 2 s at most per read
  s.set_keep_alive_timeout(2);
  s.set_keep_alive_max_count(100);
  s.set_payload_max_length(kMaxBodyBytes);  // a read-only server: a large body is refused (413) unread

  // DNS rebinding guard: on a loopback address only a loopback Host is served (a page from another
  // origin that rebinds its name to 127.0.0.1 gets 403 and never reads the run).
  // Loopback in any spelling (127.1, 0x7f000001, 2130706433, [::1]) turns the guard on.
  const bool loopback = is_loopback_address(o_.address);
  s.set_pre_routing_handler([loopback](const httplib::Request& req, httplib::Response& res) {
    if (req.headers.size() > kMaxHeaders) {
      res.status = 431;
      res.set_content("too many request headers", "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    // Read-only: any other method is refused here, before a body is waited for (a POST without
    // one used to hold its worker), OPTIONS included.
    if (req.method != "GET" && req.method != "HEAD") {
      res.status = 405;
      res.set_header("Allow", "GET, HEAD");
      res.set_header("Connection", "close");
      res.set_content("the dashboard is read-only", "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!loopback) return httplib::Server::HandlerResponse::Unhandled;
    std::string host = req.get_header_value("Host");  // name[:port] or [v6]:port
    if (!host.empty() && host.front() == '[') {
      host = host.substr(0, std::min(host.size(), host.find(']') + 1));
    } else {
      host = host.substr(0, host.find(':'));
    }
    if (host.empty() || is_loopback_address(host)) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 403;
    res.set_content("the dashboard answers only to a loopback Host", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  s.Get("/api/info", [this](const httplib::Request&, httplib::Response& res) {
    json j{{"mode", feed_ ? "live" : "replay"},
           {"runs", runs_.size()},
           {"assets_bytes", embedded_bytes()}};
    res.set_header("Cache-Control", "no-store");
    res.set_content(j.dump(), "application/json");
  });
  // At most 9 digits (a longer index is no run: the catch-all answers 404, never a stoul throw).
  s.Get(R"(/api/run/(\d{1,9}))", [this](const httplib::Request& req, httplib::Response& res) {
    const auto i = std::stoul(req.matches[1].str());
    if (i >= runs_.size()) {
      res.status = 404;
      res.set_content("no run " + std::to_string(i), "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(runs_[i], "application/json");
  });
  s.Get("/api/live", [this](const httplib::Request&, httplib::Response& res) {
    if (!feed_) {
      res.status = 404;
      res.set_content("no live feed (replay)", "text/plain");
      return;
    }
    auto client = feed_->subscribe();
    if (!client) {
      res.status = 503;
      res.set_content("too many dashboard clients", "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    auto idle = std::make_shared<int>(0);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, client, idle](std::size_t, httplib::DataSink& sink) {
          if (stopping_) return false;
          std::string buf;
          if (!client->next(buf, std::chrono::milliseconds(200))) {
            if (client->dropped()) return false;  // too slow: disconnect
            sink.done();                          // the feed ended
            return true;
          }
          if (buf.empty()) {
            if (++*idle < 5) return true;
            buf = ": keep-alive\n\n";  // also detects a client that went away
          }
          *idle = 0;
          return sink.write(buf.data(), buf.size());
        },
        [client](bool) { client->close(); });
  });
  s.Get(".*", [](const httplib::Request& req, httplib::Response& res) {
    const Asset* a = find_asset(req.path);
    if (!a) {
      res.status = 404;
      res.set_content("not found: " + req.path, "text/plain");
      return;
    }
    std::string type(a->content_type);
    if (type.rfind("text/", 0) == 0) type += "; charset=utf-8";
    res.set_content(std::string(a->data), type);
  });

  if (o_.port == 0) {
    port_ = s.bind_to_any_port(o_.address);
    if (port_ < 0) throw std::runtime_error("cannot bind " + o_.address + " (any port)");
  } else {
    if (!s.bind_to_port(o_.address, o_.port)) {
      throw std::runtime_error("cannot bind " + o_.address + ":" + std::to_string(o_.port) +
                               " (in use, or not an address of this host)");
    }
    port_ = o_.port;
  }
  thread_ = std::thread([this] {
    name_this_thread("doblab.http");
    svr_->listen_after_bind();
  });
  for (int i = 0; i < 400 && !svr_->is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return port_;
}

void DashboardServer::stop() {
  if (stopping_.exchange(true)) return;
  if (svr_) svr_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string DashboardServer::url() const {
  const bool v6 = o_.address.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + o_.address + "]" : o_.address) + ":" + std::to_string(port_) + "/";
}

}  // namespace doblab::dashboard
