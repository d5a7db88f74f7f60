#include "dashboard/server.hpp"

#include <asio.hpp>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <array>
#include <cstdio>

#include "core/base/http_address.hpp"
#include "core/base/thread_name.hpp"
#include "dashboard/assets.hpp"
#include "dashboard/http_request.hpp"

namespace doblab::dashboard {

using nlohmann::json;
using asio::ip::tcp;

namespace {

constexpr std::size_t kWriteSlice = 64 * 1024;               // a write's progress is checked per slice
constexpr auto kLivePoll = std::chrono::milliseconds(25);    // a live client's queue is looked at
constexpr int kKeepAlivePolls = 40;                          // an idle live stream: a comment each second

// One answer: a body (owned or a static asset) or, with `live`, a Server-Sent Events stream.
struct Reply {
  int status = 200;
  std::string content_type = "text/plain";
  std::string_view body;
  std::shared_ptr<const std::string> owner;  // keeps `body` alive when it is not static
  std::string extra_headers;                 // "Name: value\r\n"…
  bool close = false;
  std::shared_ptr<FeedClient> live;

  static Reply text(int status, std::string message, bool close = false) {
    Reply r;
    r.status = status;
    r.owner = std::make_shared<const std::string>(std::move(message));
    r.body = *r.owner;
    r.close = close;
    return r;
  }
};

// The routes of the page (server.hpp), and the guards every request passes first.
struct Router {
  const std::vector<std::shared_ptr<const std::string>>& runs;
  LiveFeed* feed;
  bool loopback;  // listening on loopback: only a loopback Host is served (DNS rebinding guard)

  Reply route(const HttpRequest& req) const {
    if (req.method != "GET" && req.method != "HEAD") {  // before any body is waited for
      Reply r = Reply::text(405, "the dashboard is read-only", true);
      r.extra_headers = "Allow: GET, HEAD\r\n";
      return r;
    }
    if (req.has_body) return Reply::text(413, "the dashboard reads no request body", true);
    if (!host_allowed(req)) return Reply::text(403, "the dashboard answers only to a loopback Host");
    if (req.path == "/api/info") return info();
    if (req.path.rfind("/api/run/", 0) == 0) return run(req.path.substr(9));
    if (req.path == "/api/live") return live(req.method == "HEAD");
    return asset(req.path);
  }

  bool host_allowed(const HttpRequest& req) const {
    if (!loopback) return true;
    const std::string* h = req.header("host");  // name[:port] or [v6]:port
    std::string host = h ? *h : std::string();
    if (!host.empty() && host.front() == '[') {
      host = host.substr(0, std::min(host.size(), host.find(']') + 1));
    } else {
      host = host.substr(0, host.find(':'));
    }
    return host.empty() || is_loopback_address(host);
  }

  Reply info() const {
    json j{{"mode", feed ? "live" : "replay"}, {"runs", runs.size()}, {"assets_bytes", embedded_bytes()}};
    Reply r = Reply::text(200, j.dump());
    r.content_type = "application/json";
    r.extra_headers = "Cache-Control: no-store\r\n";
    return r;
  }

  // At most 9 digits: a longer index is no run (404), never an overflow.
  Reply run(const std::string& index) const {
    const bool digits = !index.empty() && index.size() <= 9 && index.find_first_not_of("0123456789") == std::string::npos;
    const std::size_t i = digits ? std::stoul(index) : runs.size();
    if (i >= runs.size()) return Reply::text(404, "no run " + index.substr(0, 32));
    Reply r;
    r.owner = runs[i];
    r.body = *r.owner;
    r.content_type = "application/json";
    r.extra_headers = "Cache-Control: no-store\r\n";
    return r;
  }

  Reply live(bool head_only) const {
    if (!feed) return Reply::text(404, "no live feed (replay)");
    Reply r;
    r.content_type = "text/event-stream";
    r.extra_headers = "Cache-Control: no-cache\r\nX-Accel-Buffering: no\r\n";
    if (head_only) return r;
    r.live = feed->subscribe();
    if (!r.live) return Reply::text(503, "too many dashboard clients");
    return r;
  }

  static Reply asset(const std::string& path) {
    const Asset* a = find_asset(path);
    if (!a) return Reply::text(404, "not found: " + path.substr(0, 256));
    Reply r;
    r.body = a->data;
    r.content_type = std::string(a->content_type);
    if (r.content_type.rfind("text/", 0) == 0) r.content_type += "; charset=utf-8";
    return r;
  }
};

// The status line and headers; a HEAD request gets the Content-Length of the body it is not sent.
std::string reply_head(const Reply& r, bool chunked) {
  std::string h = status_line(r.status);
  h.append("Content-Type: ").append(r.content_type).append("\r\n").append(r.extra_headers);
  if (r.live && chunked) {
    h.append("Transfer-Encoding: chunked\r\n");
  } else if (!r.live) {
    h.append("Content-Length: ").append(std::to_string(r.body.size())).append("\r\n");
  }
  if (r.close || (r.live && !chunked)) h.append("Connection: close\r\n");
  return h.append("\r\n");
}

std::string chunk(const std::string& data) {
  char size[24];
  std::snprintf(size, sizeof size, "%zx\r\n", data.size());
  return std::string(size).append(data).append("\r\n");
}

// One client connection: read a head (within the request timeout), answer, repeat; or stream the
// live feed until it ends, the client is dropped by the feed, or a write makes no progress.
class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket s, const Router& router, const ServerOptions& o)
      : sock_(std::move(s)), deadline_(sock_.get_executor()), poll_(sock_.get_executor()), router_(router), o_(o) {}

  void start() { await_head(); }

  void close() {
    asio::error_code ignored;
    sock_.shutdown(tcp::socket::shutdown_both, ignored);
    sock_.close(ignored);
    deadline_.cancel();
    poll_.cancel();
    if (live_) live_->close();
  }

 private:
  // The next request's head must be complete within the request timeout (idle or slowloris).
  void await_head() {
    if (++requests_ > o_.max_requests) return close();
    arm(o_.request_timeout_s);
    parse_or_read();
  }

  void parse_or_read() {
    if (const std::size_t end = find_head_end(in_)) return on_head(end);
    if (in_.size() > kMaxHeadBytes) return send(Reply::text(431, "request head larger than 16 KiB", true));
    auto self = shared_from_this();
    sock_.async_read_some(asio::buffer(buf_), [this, self](asio::error_code ec, std::size_t n) {
      if (ec) return close();
      in_.append(buf_.data(), n);
      parse_or_read();
    });
  }

  void on_head(std::size_t end) {
    HttpParse p = parse_request_head(std::string_view(in_).substr(0, end));
    in_.erase(0, end);  // what follows is the next pipelined request
    if (p.refusal) return send(Reply::text(p.refusal->status, p.refusal->reason, true));
    head_only_ = p.request->method == "HEAD";
    chunked_ = p.request->minor >= 1;
    Reply r = router_.route(*p.request);
    r.close = r.close || !p.request->keep_alive;
    send(std::move(r));
  }

  void send(Reply r) {
    reply_ = std::move(r);
    out_ = reply_head(reply_, chunked_);
    if (!head_only_ && !reply_.live) out_.append(reply_.body);  // small bodies: one buffer
    write_out([this] { after_reply(); });
  }

  void after_reply() {
    if (reply_.live) {
      live_ = std::move(reply_.live);
      return wait_poll();
    }
    if (reply_.close) return close();
    reply_ = Reply();
    await_head();
  }

  // Writes out_ in slices; each slice must go within the write timeout.
  template <class Done>
  void write_out(Done done, std::size_t from = 0) {
    if (from >= out_.size()) {
      disarm();
      return done();
    }
    const std::size_t n = std::min(kWriteSlice, out_.size() - from);
    arm(o_.write_timeout_s);
    writing_ = true;
    auto self = shared_from_this();
    asio::async_write(sock_, asio::buffer(out_.data() + from, n), [this, self, done, from](asio::error_code ec, std::size_t w) {
      writing_ = false;
      if (ec) return close();
      write_out(done, from + w);
    });
  }

  // The live stream, looked at every kLivePoll whether a write is under way or not: a client the
  // feed dropped (too slow) is closed at once; otherwise the queued messages are sent, a comment
  // after a quiet second (it also finds a client that went away), the end chunk when the feed ends.
  void pump() {
    if (live_->dropped()) return close();
    if (!writing_ && !send_live()) return;
    wait_poll();
  }

  // False when the stream ended (its last write closes the connection).
  bool send_live() {
    std::string msgs;
    if (!live_->next(msgs, std::chrono::milliseconds(0))) {
      if (live_->dropped()) {
        close();
      } else {
        out_ = chunked_ ? "0\r\n\r\n" : "";
        write_out([this] { close(); });
      }
      return false;
    }
    if (msgs.empty() && ++idle_polls_ >= kKeepAlivePolls) msgs = ": keep-alive\n\n";
    if (msgs.empty()) return true;
    idle_polls_ = 0;
    out_ = chunked_ ? chunk(msgs) : std::move(msgs);
    write_out([] {});
    return true;
  }

  void wait_poll() {
    poll_.expires_after(kLivePoll);
    auto self = shared_from_this();
    poll_.async_wait([this, self](asio::error_code ec) {
      if (!ec) pump();
    });
  }

  // One deadline per connection: reading a head or making progress on a write.
  void arm(int seconds) {
    deadline_.expires_after(std::chrono::seconds(seconds));
    auto self = shared_from_this();
    deadline_.async_wait([this, self](asio::error_code ec) {
      if (ec || deadline_.expiry() > asio::steady_timer::clock_type::now()) return;  // re-armed
      close();
    });
  }

  void disarm() { deadline_.expires_at(asio::steady_timer::time_point::max()); }

  tcp::socket sock_;
  asio::steady_timer deadline_, poll_;
  const Router& router_;
  const ServerOptions& o_;
  std::array<char, 4096> buf_{};
  std::string in_, out_;
  Reply reply_;
  std::shared_ptr<FeedClient> live_;
  int requests_ = 0, idle_polls_ = 0;
  bool head_only_ = false, chunked_ = true, writing_ = false;
};

}  // namespace

struct DashboardServer::Io {
  asio::io_context ctx{1};
  tcp::acceptor acceptor{ctx};
  asio::steady_timer retry{ctx};
  std::unique_ptr<Router> router;
  std::vector<std::weak_ptr<Connection>> connections;  // the io thread's only

  std::size_t live_connections() {
    connections.erase(std::remove_if(connections.begin(), connections.end(), [](const auto& w) { return w.expired(); }),
                      connections.end());
    return connections.size();
  }
};

DashboardServer::DashboardServer(ServerOptions o) : o_(std::move(o)), io_(std::make_unique<Io>()) {}

DashboardServer::~DashboardServer() { stop(); }

void DashboardServer::add_run(const json& run) { runs_.push_back(std::make_shared<const std::string>(run.dump())); }

void DashboardServer::attach_feed(LiveFeed* feed) { feed_ = feed; }

namespace {

// The address as getaddrinfo reads it (127.1 and 0x7f000001 too, as inet_aton does; a name).
tcp::endpoint listen_endpoint(asio::io_context& ctx, const std::string& address, int port) {
  tcp::resolver resolver(ctx);
  asio::error_code ec;
  const auto found = resolver.resolve(address, std::to_string(port), tcp::resolver::passive, ec);
  if (ec || found.empty()) throw std::runtime_error("cannot bind " + address + ": not an address (" + ec.message() + ")");
  return found.begin()->endpoint();
}

}  // namespace

int DashboardServer::start() {
  io_->router = std::make_unique<Router>(Router{runs_, feed_, is_loopback_address(o_.address)});
  const tcp::endpoint ep = listen_endpoint(io_->ctx, o_.address, o_.port);
  tcp::acceptor& a = io_->acceptor;
  asio::error_code ec;
  a.open(ep.protocol(), ec);
  if (!ec) a.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec && o_.send_buffer_bytes > 0) a.set_option(asio::socket_base::send_buffer_size(o_.send_buffer_bytes), ec);  // inherited
  if (!ec) a.bind(ep, ec);
  if (!ec) a.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("cannot bind " + o_.address + ":" + std::to_string(o_.port) +
                             " (in use, or not an address of this host: " + ec.message() + ")");
  }
  port_ = a.local_endpoint().port();
  accept_next();
  thread_ = std::thread([this] {
    name_this_thread("doblab.http");
    io_->ctx.run();
  });
  return port_;
}

void DashboardServer::accept_next() {
  io_->acceptor.async_accept([this](asio::error_code ec, tcp::socket s) {
    if (stopping_ || !io_->acceptor.is_open()) return;
    if (ec) {  // out of descriptors, say: try again shortly rather than spin
      io_->retry.expires_after(std::chrono::milliseconds(100));
      io_->retry.async_wait([this](asio::error_code e) {
        if (!e) accept_next();
      });
      return;
    }
    if (io_->live_connections() < o_.max_connections) {
      auto c = std::make_shared<Connection>(std::move(s), *io_->router, o_);
      io_->connections.push_back(c);
      c->start();
    }  // else: `s` is closed here, at once
    accept_next();
  });
}

void DashboardServer::stop() {
  if (stopping_.exchange(true)) return;
  if (!thread_.joinable()) return;
  asio::post(io_->ctx, [this] {
    asio::error_code ignored;
    io_->acceptor.close(ignored);
    io_->retry.cancel();
    for (auto& w : io_->connections) {
      if (auto c = w.lock()) c->close();
    }
    io_->ctx.stop();
  });
  thread_.join();
}

std::string DashboardServer::url() const {
  const bool v6 = o_.address.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + o_.address + "]" : o_.address) + ":" + std::to_string(port_) + "/";
}

}  // namespace doblab::dashboard
