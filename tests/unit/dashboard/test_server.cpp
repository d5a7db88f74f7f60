#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <thread>

#include "core/scenario/config.hpp"
#include "dashboard/assets.hpp"
#include "dashboard/live_dashboard.hpp"
#include "dashboard/server.hpp"
#include "tests/unit/dashboard/dashboard_sse_parse.hpp"

using namespace doblab::dashboard;
using doblab::test::take_sse;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Pushes n plant+controller samples as fast as it can; returns pushes per second.
double produce(LiveFeed& feed, std::int64_t k0, std::int64_t n) {
  const double t0 = now_s();
  for (std::int64_t k = k0; k < k0 + n; ++k) {
    FeedSample p;
    p.k = k;
    p.q_ref = 1.0;
    p.t = 1e-4 * static_cast<double>(k);
    p.q = 1e-6 * static_cast<double>(k);
    p.latency_us = 60.0;
    p.has_controller = true;
    feed.push(p);
  }
  return static_cast<double>(n) / (now_s() - t0);
}

// A connected socket that has sent `bytes` (perhaps nothing, perhaps part of a head); -1 on failure.
int open_client(int port, const std::string& bytes, int rcvbuf = 0) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      (!bytes.empty() && ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(bytes.size()))) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// A client that sends the request and then never reads: its socket buffers fill up.
int stalled_client(int port) {
  return open_client(port, "GET /api/live HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/event-stream\r\n\r\n", 4096);
}

// Has the server closed this connection (end of stream readable now)? Data is read and skipped.
bool closed_by_server(int fd) {
  char buf[4096];
  for (int i = 0; i < 1000; ++i) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n == 0) return true;
    if (n < 0) return errno != EAGAIN && errno != EWOULDBLOCK;
  }
  return false;
}

// Sends one raw request and returns the first bytes of the answer ("" when none came within 1 s).
std::string raw_answer(int port, const std::string& req) {
  const int fd = open_client(port, req);
  if (fd < 0) return "";
  timeval tv{1, 0};  // bounded: an answer within 1 s or none
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  char buf[64] = {};
  const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
  ::close(fd);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
}

// Sends one raw request and returns everything the server sends until it closes (at most 64 KiB,
// each read bounded by 1 s).
std::string raw_reply(int port, const std::string& req) {
  const int fd = open_client(port, req);
  if (fd < 0) return "";
  timeval tv{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string out;
  char buf[4096];
  for (ssize_t n; out.size() < 65536 && (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  return out;
}

}  // namespace

// A POST without a body (no Content-Length) is answered at once, not after a body that never
// comes (it held a worker until the client gave up).
TEST(DashboardServer, APostWithoutABodyIsRefusedAtOnce) {
  DashboardServer server;
  server.add_run({{"meta", {{"name", "a"}}}});
  const int port = server.start();
  const std::string answer = raw_answer(port, "POST /api/info HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  ASSERT_FALSE(answer.empty()) << "no answer within 1 s";
  EXPECT_EQ(answer.rfind("HTTP/1.1 405", 0), 0u) << answer;
}

TEST(DashboardServer, ParsesAddrPort) {
  EXPECT_EQ(parse_http_address("8080"), (std::pair<std::string, int>{"127.0.0.1", 8080}));
  EXPECT_EQ(parse_http_address("0.0.0.0:9"), (std::pair<std::string, int>{"0.0.0.0", 9}));
  EXPECT_EQ(parse_http_address("::1:0"), (std::pair<std::string, int>{"::1", 0}));
  EXPECT_THROW(parse_http_address("70000"), std::invalid_argument);
  EXPECT_THROW(parse_http_address("localhost:"), std::invalid_argument);
  EXPECT_THROW(parse_http_address(":80"), std::invalid_argument);
  EXPECT_THROW(parse_http_address("80x"), std::invalid_argument);
}

TEST(DashboardServer, ServesThePageRunsAndIsReadOnly) {
  DashboardServer server;
  server.add_run({{"meta", {{"name", "a"}}}});
  const int port = server.start();
  ASSERT_GT(port, 0);
  EXPECT_EQ(server.url(), "http://127.0.0.1:" + std::to_string(port) + "/");
  httplib::Client cli("127.0.0.1", port);
  auto page = cli.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("uPlot.iife.min.js"), std::string::npos);
  auto uplot = cli.Get("/uPlot.iife.min.js");
  ASSERT_TRUE(uplot);
  EXPECT_EQ(uplot->status, 200);
  EXPECT_EQ(uplot->body.size(), find_asset("/uPlot.iife.min.js")->data.size());
  EXPECT_GT(uplot->body.size(), 10000u);
  auto info = cli.Get("/api/info");
  ASSERT_TRUE(info);
  const auto j = nlohmann::json::parse(info->body);
  EXPECT_EQ(j["mode"], "replay");
  EXPECT_EQ(j["runs"], 1);
  auto run = cli.Get("/api/run/0");
  ASSERT_TRUE(run);
  EXPECT_EQ(nlohmann::json::parse(run->body)["meta"]["name"], "a");
  EXPECT_EQ(cli.Get("/api/run/1")->status, 404);
  EXPECT_EQ(cli.Get("/api/live")->status, 404);  // replay has no live feed
  EXPECT_EQ(cli.Post("/api/run/0", "x", "text/plain")->status, 405);
  // Other methods too (405 with Allow), and a run index beyond any run is 404, never a 500.
  auto options = cli.Options("/");
  ASSERT_TRUE(options);
  EXPECT_EQ(options->status, 405);
  EXPECT_EQ(options->get_header_value("Allow"), "GET, HEAD");
  auto huge = cli.Get("/api/run/99999999999999999999");
  ASSERT_TRUE(huge);
  EXPECT_EQ(huge->status, 404);
  EXPECT_FALSE(huge->has_header("EXCEPTION_WHAT"));
  // DNS rebinding: another origin's Host is refused; loopback names are served.
  EXPECT_EQ(cli.Get("/api/run/0", {{"Host", "evil.example:" + std::to_string(port)}})->status, 403);
  EXPECT_EQ(cli.Get("/api/run/0", {{"Host", "localhost:" + std::to_string(port)}})->status, 200);
  // The same port again is an error, not a shared port.
  ServerOptions o;
  o.port = port;
  DashboardServer second(o);
  EXPECT_THROW(second.start(), std::runtime_error);
}

TEST(DashboardServer, LiveStreamIsServerSentEventsWithColumnarSamples) {
  FeedConfig fc;
  fc.tick_s = 0.02;
  LiveFeed feed(fc);
  feed.set_meta({{"name", "sse"}});
  feed.start();
  DashboardServer server;
  server.attach_feed(&feed);
  const int port = server.start();
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(5, 0);
  std::string buf, content_type;
  std::vector<doblab::test::SseMessage> msgs;
  std::thread producer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    produce(feed, 0, 500);
  });
  const double deadline = now_s() + 10.0;
  auto res = cli.Get(
      "/api/live",
      [&](const httplib::Response& r) {
        content_type = r.get_header_value("Content-Type");
        return true;
      },
      [&](const char* data, std::size_t n) {
        buf.append(data, n);
        for (auto& m : take_sse(buf)) msgs.push_back(std::move(m));
        std::int64_t last = -1;
        for (const auto& m : msgs) {
          if (m.event == "samples" && !m.data["k"].empty()) last = m.data["k"].back();
        }
        return last < 499 && now_s() < deadline;  // stop reading once the newest sample came
      });
  producer.join();
  EXPECT_EQ(content_type, "text/event-stream");
  ASSERT_GE(msgs.size(), 2u);
  EXPECT_EQ(msgs[0].event, "meta");
  EXPECT_EQ(msgs[0].data["name"], "sse");
  std::int64_t prev_id = -1, last_k = -1;
  for (const auto& m : msgs) {
    ASSERT_FALSE(m.id.empty());
    if (m.event != "samples") continue;
    EXPECT_GT(std::stoll(m.id), prev_id);
    prev_id = std::stoll(m.id);
    for (const auto& c : series_columns()) ASSERT_TRUE(m.data.contains(c)) << c;
    ASSERT_EQ(m.data["q"].size(), m.data["k"].size());
    for (std::size_t i = 0; i < m.data["k"].size(); ++i) {
      const std::int64_t k = m.data["k"][i];
      ASSERT_GT(k, last_k);
      last_k = k;
      ASSERT_DOUBLE_EQ(m.data["q"][i].get<double>(), 1e-6 * static_cast<double>(k));
      ASSERT_DOUBLE_EQ(m.data["latency_us"][i].get<double>(), 60.0);
    }
  }
  EXPECT_EQ(last_k, 499);
  server.stop();
  feed.stop();
}

// A stalled client is dropped and the producer never waits for it. The producer's push rate
// with a reading client and with a stalled one is measured and reported (tests never assert
// times); what is asserted is that the stalled client is dropped and every push returned.
TEST(DashboardServer, StalledClientIsDroppedWhileTheProducerKeepsItsRate) {
  FeedConfig fc;
  fc.tick_s = 0.02;
  fc.max_points_per_second = 2000;  // ≈ 300 kB/s of SSE: far more than a stalled 4 KiB socket takes
  fc.burst_points = 200;
  fc.max_client_bytes = 64 * 1024;
  LiveFeed feed(fc);
  feed.start();
  ServerOptions so;
  so.send_buffer_bytes = 4096;
  so.write_timeout_s = 30;  // longer than the test: the drop must come from the feed's queue bound
  DashboardServer server(so);
  server.attach_feed(&feed);
  const int port = server.start();

  // Reading client first: its rate is the reference.
  httplib::Client reader("127.0.0.1", port);
  std::atomic<bool> stop_reading{false};
  std::atomic<std::int64_t> read_bytes{0};
  std::thread reading([&] {
    reader.Get("/api/live", [&](const char*, std::size_t n) {
      read_bytes += static_cast<std::int64_t>(n);
      return !stop_reading.load();
    });
  });
  for (int i = 0; i < 200 && feed.stats().clients == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(feed.stats().clients, 1);
  const std::int64_t n = 100000;
  std::int64_t k = 0;
  double with_reader = 0.0;
  for (int round = 0; round < 5; ++round, k += n) {
    with_reader += produce(feed, k, n) / 5.0;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const int fd = stalled_client(port);
  ASSERT_GE(fd, 0);
  for (int i = 0; i < 200 && feed.stats().clients < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(feed.stats().clients, 2);
  double with_stalled = 0.0;
  int rounds = 0;
  for (; rounds < 200 && (feed.stats().clients_dropped == 0 || rounds < 5); ++rounds, k += n) {
    with_stalled += produce(feed, k, n);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  with_stalled /= rounds;
  const auto s = feed.stats();
  EXPECT_EQ(s.clients_dropped, 1);
  EXPECT_EQ(s.clients, 1);  // the reader is still there
  EXPECT_EQ(s.samples_pushed + s.overflow, k);  // every push returned
  const std::int64_t before = read_bytes.load();
  produce(feed, k, 1000);
  for (int i = 0; i < 100 && read_bytes.load() == before; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GT(read_bytes.load(), before);  // and still receiving
  stop_reading = true;
  produce(feed, k + 1000, 1000);
  reading.join();
  ::close(fd);
  server.stop();
  feed.stop();
  std::printf("producer: %.3g samples/s with a reading client, %.3g with a stalled one too (ratio %.2f); "
              "feed overflow %lld of %lld records (the feed drains at its tick, the producer here runs unpaced)\n",
              with_reader, with_stalled, with_stalled / with_reader, static_cast<long long>(s.overflow),
              static_cast<long long>(k));
  RecordProperty("producer_rate_reading_client", std::to_string(with_reader));
  RecordProperty("producer_rate_stalled_client", std::to_string(with_stalled));
}

TEST(DashboardServer, LiveDashboardServesMetaWithPredictionThenTheEnd) {
  const doblab::Scenario s = doblab::load_scenario(std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig6_regulation.yaml");
  LiveDashboard dash("0", s, {{"run_id", "42"}});
  const std::string url = dash.url();
  ASSERT_EQ(url.rfind("http://127.0.0.1:", 0), 0u) << url;
  const int port = std::stoi(url.substr(17));
  for (std::int64_t k = 0; k < 100; ++k) {
    FeedSample p;
    p.k = k;
    p.t = 1e-4 * static_cast<double>(k);
    p.q_ref = 1.0;
    p.q = 0.01 * static_cast<double>(k);
    p.current = 2.0;
    p.current_applied = 2.0;
    p.tau_dis = 0.0;
    p.tau_hat = 0.1;
    p.latency_us = 50.0;
    dash.feed().push(p);
  }
  std::thread ender([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    dash.finish(0.5);
  });
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(5, 0);
  std::string buf;
  std::vector<doblab::test::SseMessage> msgs;
  bool ended = false;
  cli.Get("/api/live", [&](const char* d, std::size_t n) {
    buf.append(d, n);
    for (auto& m : take_sse(buf)) {
      ended |= m.event == "end";
      msgs.push_back(std::move(m));
    }
    return !ended;
  });
  ender.join();
  ASSERT_FALSE(msgs.empty());
  EXPECT_EQ(msgs[0].event, "meta");
  EXPECT_EQ(msgs[0].data["run_id"], "42");
  EXPECT_NEAR(msgs[0].data["x"].get<double>(), 0.1, 1e-12);
  EXPECT_TRUE(msgs[0].data["prediction"]["stable"].get<bool>());
  EXPECT_EQ(msgs[0].data["prediction"]["response"]["q"].size(), 4000u);
  EXPECT_TRUE(ended);
  std::int64_t last = -1;
  for (const auto& m : msgs) {
    if (m.event == "samples" && !m.data["k"].empty()) last = m.data["k"].back();
  }
  EXPECT_EQ(last, 99);
}

// The listener's address in every spelling: [::1]:0 binds (the brackets were kept and the bind
// failed), and loopback spelled 127.1, 0x7f000001 or 2130706433 keeps the DNS-rebinding guard on
// (it was off unless the address read 127.0.0.1, ::1 or localhost).
TEST(DashboardServer, LoopbackInAnySpellingIsGuardedAndV6Binds) {
  EXPECT_EQ(parse_http_address("[::1]:0"), (std::pair<std::string, int>{"::1", 0}));
  for (const char* a : {"127.0.0.1", "127.1", "0x7f000001", "2130706433", "127.9.9.9", "::1", "[::1]", "localhost"}) {
    EXPECT_TRUE(is_loopback_address(a)) << a;
  }
  for (const char* a : {"0.0.0.0", "198.51.100.7", "::", "evil.example", "128.0.0.1", ""}) EXPECT_FALSE(is_loopback_address(a)) << a;
  for (const std::string addr : {"127.1", "::1"}) {
    ServerOptions o;
    o.address = addr;
    DashboardServer server(o);
    server.add_run({{"meta", {{"name", "a"}}}});
    const int port = server.start();
    ASSERT_GT(port, 0) << addr;
    httplib::Client cli(addr == "::1" ? "::1" : "127.0.0.1", port);
    EXPECT_EQ(cli.Get("/api/run/0", {{"Host", "evil.example:" + std::to_string(port)}})->status, 403) << addr;
    EXPECT_EQ(cli.Get("/api/run/0", {{"Host", "127.1:" + std::to_string(port)}})->status, 200) << addr;
  }
}

// A read-only server reads no large body and no endless header list: a 1 MB POST body is refused
// (413) before it is read, 200 headers get 431.
TEST(DashboardServer, LargeBodiesAndManyHeadersAreRefused) {
  DashboardServer server;
  const int port = server.start();
  ASSERT_GT(port, 0);
  // Only the headers of a 1 MiB POST are sent: the answer comes without the body being waited
  // for. (A client that wrote the whole body raced the server's close and sometimes saw a reset.)
  const std::string answer = raw_answer(port, "POST /api/run/0 HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                              "Content-Type: text/plain\r\nContent-Length: 1048576\r\n\r\n");
  ASSERT_FALSE(answer.empty()) << "no answer within 1 s: the body was waited for";
  EXPECT_EQ(answer.rfind("HTTP/1.1 405", 0), 0u) << answer;
  httplib::Client cli("127.0.0.1", port);
  httplib::Headers many;
  for (int i = 0; i < 200; ++i) many.emplace("X-Filler-" + std::to_string(i), "1");
  const auto get = cli.Get("/api/info", many);
  ASSERT_TRUE(get);
  EXPECT_EQ(get->status, 431);
  EXPECT_EQ(cli.Get("/api/info")->status, 200);
}

// No client holds the server: 200 idle connections, 30 that send half a head and stop
// (slowloris) and 50 that pipeline requests for a large run and never read leave a normal client
// served at once (cpp-httplib's worker per connection made it wait behind them, > 30 s for 200
// idle ones). A connection costs a socket and a buffer, not a thread; none of them is closed
// before its own timeout (here 30 s, longer than the test).
TEST(DashboardServer, IdleSlowAndNonReadingClientsHoldNobodyElse) {
  ServerOptions o;
  o.request_timeout_s = 30;
  o.write_timeout_s = 30;
  DashboardServer server(o);
  server.add_run({{"meta", {{"name", "big"}}}, {"filler", std::string(512 * 1024, 'x')}});
  const int port = server.start();
  std::vector<int> held;
  for (int i = 0; i < 200; ++i) held.push_back(open_client(port, ""));
  for (int i = 0; i < 30; ++i) held.push_back(open_client(port, "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: "));
  std::string pipelined;
  for (int i = 0; i < 20; ++i) pipelined += "GET /api/run/0 HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  for (int i = 0; i < 50; ++i) held.push_back(open_client(port, pipelined, 4096));
  for (int fd : held) ASSERT_GE(fd, 0);

  httplib::Client cli("127.0.0.1", port);
  cli.set_connection_timeout(5, 0);
  cli.set_read_timeout(5, 0);
  const auto info = cli.Get("/api/info");
  ASSERT_TRUE(info) << "a normal client was not answered within 5 s";
  EXPECT_EQ(info->status, 200);
  const auto run = cli.Get("/api/run/0");
  ASSERT_TRUE(run);
  EXPECT_EQ(nlohmann::json::parse(run->body)["meta"]["name"], "big");
  int closed = 0;
  for (int fd : held) closed += closed_by_server(fd) ? 1 : 0;
  EXPECT_EQ(closed, 0) << "connections were closed before their timeout";
  for (int fd : held) ::close(fd);
}

// The request timeout ends what holds a connection without a whole head: an idle connection and
// one dribbling a header byte every 50 ms are closed after request_timeout_s (1 s here), long
// before the dribble (10 s) would have ended; the server answers others all the while.
TEST(DashboardServer, AHeadNotCompleteInTimeClosesItsConnection) {
  ServerOptions o;
  o.request_timeout_s = 1;
  DashboardServer server(o);
  const int port = server.start();
  const int idle = open_client(port, "");
  const int slow = open_client(port, "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ");
  ASSERT_GE(idle, 0);
  ASSERT_GE(slow, 0);
  int dribbled = 0;
  bool slow_closed = false;
  for (; dribbled < 200 && !slow_closed; ++dribbled) {  // 200 × 50 ms = 10 s at most
    slow_closed = ::send(slow, "a", 1, MSG_NOSIGNAL) != 1 || closed_by_server(slow);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(slow_closed) << "a client dribbling its head for 10 s was kept";
  EXPECT_LT(dribbled, 200);
  EXPECT_TRUE(closed_by_server(idle));
  httplib::Client cli("127.0.0.1", port);
  EXPECT_EQ(cli.Get("/api/info")->status, 200);
  ::close(idle);
  ::close(slow);
}

// Bounded connections: beyond max_connections a new connection is closed at once (a socket and
// a buffer each, never a thread); once one leaves, a normal client is served again. HEAD gets
// the headers and the length of the body it is not sent.
TEST(DashboardServer, ConnectionsBeyondTheBoundAreClosedAndHeadHasNoBody) {
  ServerOptions o;
  o.max_connections = 4;
  o.request_timeout_s = 30;
  DashboardServer server(o);
  server.add_run({{"meta", {{"name", "a"}}}});
  const int port = server.start();
  std::vector<int> held;
  for (int i = 0; i < 4; ++i) held.push_back(open_client(port, ""));
  for (int fd : held) ASSERT_GE(fd, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // accepted (bounded wait below)
  const int fifth = open_client(port, "");
  ASSERT_GE(fifth, 0);
  bool closed = false;
  for (int i = 0; i < 100 && !closed; ++i) {
    closed = closed_by_server(fifth);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(closed) << "a fifth connection was kept beyond max_connections = 4";
  for (int fd : held) EXPECT_FALSE(closed_by_server(fd));
  ::close(fifth);
  ::close(held.back());
  held.pop_back();
  std::string head;
  for (int i = 0; i < 100 && head.empty(); ++i) {  // the server notices the close on its next accept
    head = raw_reply(port, "HEAD /api/run/0 HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  }
  EXPECT_EQ(head.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << head;
  const std::string body = nlohmann::json({{"meta", {{"name", "a"}}}}).dump();
  EXPECT_NE(head.find("Content-Length: " + std::to_string(body.size()) + "\r\n"), std::string::npos) << head;
  EXPECT_EQ(head.size(), head.find("\r\n\r\n") + 4) << head;  // nothing after the head
  for (int fd : held) ::close(fd);
}
