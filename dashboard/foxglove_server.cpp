// This unit compiles as C++17 (CMakeLists.txt): websocketpp 0.8 does not build as C++20. It
// includes no core header that needs C++20 (the messages come from foxglove_messages.cpp).
#include "dashboard/foxglove_server.hpp"
#include "core/base/thread_name.hpp"

#include <sys/resource.h>

#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "core/base/http_address.hpp"
#include "core/base/spsc_ring.hpp"
#include "core/rundir/mcap_export.hpp"
#include "core/runtime/thread_profile.hpp"

namespace doblab::dashboard {

namespace {

using Server = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
using nlohmann::json;

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::size_t kMaxClientMessage = 64 * 1024;

struct Client {
  std::map<std::uint32_t, std::uint32_t> subscription_of_channel;  // channel id → subscription id
};

std::uint64_t ns_of(double t) { return t > 0.0 ? static_cast<std::uint64_t>(std::llround(t * 1e9)) : 0; }

// Message Data: opcode 1, subscription id (u32 LE), log time (u64 LE), payload.
void message_data(std::string& out, std::uint32_t subscription, std::uint64_t ns, const std::string& payload) {
  out.assign(1, '\x01');
  for (int i = 0; i < 4; ++i) out += static_cast<char>((subscription >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) out += static_cast<char>((ns >> (8 * i)) & 0xff);
  out += payload;
}

}  // namespace

struct FoxgloveServer::Impl {
  Options o;
  Server server;
  std::thread thread;
  std::map<Hdl, Client, std::owner_less<Hdl>> clients;  // the server thread's only
  SpscRing<FoxgloveSample> ring{1u << 16};
  std::mutex events_m;
  std::deque<std::pair<std::string, double>> events;
  std::atomic<std::int64_t> overflow{0}, dropped{0};
  std::atomic<bool> finishing{false};
  int port = -1;
  std::string plant_text, controller_text, frame;  // reused per message

  std::uint32_t plant_channel(std::size_t axis) const { return static_cast<std::uint32_t>(1 + 2 * axis); }
  std::uint32_t controller_channel(std::size_t axis) const { return static_cast<std::uint32_t>(2 + 2 * axis); }
  std::uint32_t events_channel() const { return static_cast<std::uint32_t>(1 + 2 * o.axes); }

  json advertise() const {
    json channels = json::array();
    const auto add = [&](std::uint32_t id, const std::string& topic, const std::string& name, const std::string& schema) {
      channels.push_back({{"id", id}, {"topic", topic}, {"encoding", "json"}, {"schemaName", name}, {"schema", schema},
                          {"schemaEncoding", "jsonschema"}});
    };
    for (std::size_t i = 0; i < o.axes; ++i) {
      add(plant_channel(i), channel_prefix(i, o.axes) + "plant", "doblab.Plant", plant_schema());
      add(controller_channel(i), channel_prefix(i, o.axes) + "controller", "doblab.Controller", controller_schema());
    }
    add(events_channel(), "/doblab/events", "doblab.Event", json{{"type", "object"}}.dump());
    return {{"op", "advertise"}, {"channels", channels}};
  }

  bool validate(Hdl h) {
    Server::connection_ptr con = server.get_con_from_hdl(h);
    const auto& asked = con->get_requested_subprotocols();
    if (std::find(asked.begin(), asked.end(), kSubprotocol) == asked.end() || clients.size() >= o.max_clients) {
      con->set_status(websocketpp::http::status_code::bad_request);
      return false;
    }
    // As the page's server: on a loopback address only a loopback Host (no DNS rebinding).
    std::string host = con->get_request_header("Host");
    host = !host.empty() && host.front() == '[' ? host.substr(1, host.find(']') - 1) : host.substr(0, host.find(':'));
    if (is_loopback_address(o.address) && !is_loopback_address(host)) {
      con->set_status(websocketpp::http::status_code::forbidden);
      return false;
    }
    con->select_subprotocol(kSubprotocol);
    return true;
  }

  void open(Hdl h) {
    clients[h] = Client{};
    const json info{{"op", "serverInfo"}, {"name", "doblab"}, {"capabilities", json::array()},
                    {"supportedEncodings", json::array({"json"})}, {"metadata", json::object()}};
    websocketpp::lib::error_code ec;
    server.send(h, info.dump(), websocketpp::frame::opcode::text, ec);
    if (!ec) server.send(h, advertise().dump(), websocketpp::frame::opcode::text, ec);
  }

  void drop(Hdl h, websocketpp::close::status::value code, const std::string& why) {
    websocketpp::lib::error_code ec;
    server.close(h, code, why, ec);
    if (clients.erase(h)) dropped.fetch_add(1);
  }

  // subscribe / unsubscribe; anything else closes the client.
  void message(Hdl h, Server::message_ptr m) {
    auto it = clients.find(h);
    if (it == clients.end()) return;
    if (m->get_opcode() != websocketpp::frame::opcode::text) {
      return drop(h, websocketpp::close::status::policy_violation, "read-only server: no binary client messages");
    }
    const json j = json::parse(m->get_payload(), nullptr, false);
    const std::string op = j.is_object() && j.contains("op") && j["op"].is_string() ? j["op"].get<std::string>() : "";
    if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
      for (const json& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
            !s["channelId"].is_number_unsigned() || s["channelId"].get<std::uint32_t>() > events_channel() ||
            s["channelId"].get<std::uint32_t>() == 0) {
          return drop(h, websocketpp::close::status::policy_violation, "subscribe: {id, channelId} of an advertised channel");
        }
        it->second.subscription_of_channel[s["channelId"].get<std::uint32_t>()] = s["id"].get<std::uint32_t>();
      }
    } else if (op == "unsubscribe" && j.contains("subscriptionIds") && j["subscriptionIds"].is_array()) {
      auto& subs = it->second.subscription_of_channel;
      for (const json& id : j["subscriptionIds"]) {
        for (auto s = subs.begin(); s != subs.end();) s = id.is_number() && s->second == id.get<std::uint32_t>() ? subs.erase(s) : std::next(s);
      }
    } else {
      drop(h, websocketpp::close::status::policy_violation, "expected a JSON object with op subscribe or unsubscribe");
    }
  }

  // To every client subscribed to `channel`; a client too far behind is closed.
  void fan_out(std::uint32_t channel, std::uint64_t ns, const std::string& payload) {
    std::vector<Hdl> slow;
    for (auto& [h, c] : clients) {
      const auto s = c.subscription_of_channel.find(channel);
      if (s == c.subscription_of_channel.end()) continue;
      websocketpp::lib::error_code gone;
      Server::connection_ptr con = server.get_con_from_hdl(h, gone);
      if (gone) continue;
      if (con->get_buffered_amount() > o.max_client_bytes) {
        slow.push_back(h);
        continue;
      }
      message_data(frame, s->second, ns, payload);
      websocketpp::lib::error_code ec;
      server.send(h, frame.data(), frame.size(), websocketpp::frame::opcode::binary, ec);
    }
    for (Hdl h : slow) drop(h, websocketpp::close::status::policy_violation, "client too slow: its queue is full");
  }

  void pump() {
    ring.drain([this](const FoxgloveSample& it) {
      if (it.axis >= o.axes) return;
      foxglove_messages(it, plant_text, controller_text);
      fan_out(plant_channel(it.axis), ns_of(it.t), plant_text);
      fan_out(controller_channel(it.axis), ns_of(it.t), controller_text);
    });
    std::deque<std::pair<std::string, double>> ev;
    {
      std::lock_guard<std::mutex> lock(events_m);
      ev.swap(events);
    }
    for (const auto& [line, t] : ev) fan_out(events_channel(), ns_of(t), line);
  }

  void tick() {
    pump();
    if (!finishing) server.set_timer(10, [this](const websocketpp::lib::error_code&) { tick(); });
  }
};

FoxgloveServer::FoxgloveServer(Options o) : impl_(std::make_unique<Impl>()) { impl_->o = std::move(o); }

FoxgloveServer::~FoxgloveServer() { finish(); }

int FoxgloveServer::start() {
  Impl& m = *impl_;
  Server& s = m.server;
  s.clear_access_channels(websocketpp::log::alevel::all);
  s.clear_error_channels(websocketpp::log::elevel::all);
  s.init_asio();
  s.set_reuse_addr(true);
  s.set_max_message_size(kMaxClientMessage);  // a larger client message closes it (1009)
  s.set_validate_handler([&m](Hdl h) { return m.validate(h); });
  s.set_open_handler([&m](Hdl h) { m.open(h); });
  s.set_close_handler([&m](Hdl h) {
    websocketpp::lib::error_code gone;
    Server::connection_ptr con = m.server.get_con_from_hdl(h, gone);
    const bool too_big = !gone && con->get_local_close_code() == websocketpp::close::status::message_too_big;
    if (m.clients.erase(h) && too_big) m.dropped.fetch_add(1);  // closed by the library: over 64 KiB
  });
  s.set_fail_handler([&m](Hdl h) { m.clients.erase(h); });
  s.set_message_handler([&m](Hdl h, Server::message_ptr msg) { m.message(h, msg); });
  s.set_tcp_post_init_handler([&m](Hdl h) {  // the accepted socket (open by now)
    websocketpp::lib::error_code gone;
    Server::connection_ptr con = m.server.get_con_from_hdl(h, gone);
    asio::error_code ignored;  // the system's buffer stays if the option is refused
    if (!gone && m.o.sndbuf > 0) con->get_socket().set_option(asio::socket_base::send_buffer_size(m.o.sndbuf), ignored);
  });
  asio::error_code ec;
  const asio::ip::address addr = asio::ip::make_address(m.o.address, ec);
  if (ec) throw std::runtime_error("--foxglove " + m.o.address + ": not an IP address");
  websocketpp::lib::error_code wec;
  s.listen(asio::ip::tcp::endpoint(addr, static_cast<unsigned short>(m.o.port)), wec);
  if (wec) throw std::runtime_error("--foxglove " + m.o.address + ":" + std::to_string(m.o.port) + ": " + wec.message());
  s.start_accept(wec);
  m.port = s.get_local_endpoint(wec).port();
  m.tick();
  m.thread = std::thread([&s] {
    name_this_thread("doblab.foxglove");
    // The feed yields the CPU to the loop's processes (nice 19): behind, it falls back on its
    // ring and the per-client bound (counted in summary.json), never on the loop.
    setpriority(PRIO_PROCESS, static_cast<id_t>(runtime::current_tid()), 19);
    s.run();
  });
  return m.port;
}

std::string FoxgloveServer::url() const {
  const std::string& a = impl_->o.address;
  return "ws://" + (a.find(':') != std::string::npos ? "[" + a + "]" : a) + ":" + std::to_string(impl_->port) + "/";
}

void FoxgloveServer::push(const FoxgloveSample& s) {
  if (!impl_->ring.push(s)) impl_->overflow.fetch_add(1);
}

void FoxgloveServer::push_event(const std::string& line, double t) {
  std::lock_guard<std::mutex> lock(impl_->events_m);
  if (impl_->events.size() < 4096) impl_->events.emplace_back(line, t);
}

void FoxgloveServer::finish() {
  Impl& m = *impl_;
  if (!m.thread.joinable() || m.finishing.exchange(true)) return;
  asio::post(m.server.get_io_service(), [&m] {
    m.pump();
    websocketpp::lib::error_code ec;
    m.server.stop_listening(ec);
    for (auto& [h, c] : m.clients) m.server.close(h, websocketpp::close::status::going_away, "the run ended", ec);
  });
  // The closes are sent and answered (bounded: 2 s), then the loop stops.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  asio::post(m.server.get_io_service(), [&m] { m.server.stop(); });
  m.thread.join();
}

std::int64_t FoxgloveServer::overflow() const { return impl_->overflow.load(); }
std::int64_t FoxgloveServer::clients_dropped() const { return impl_->dropped.load(); }

}  // namespace doblab::dashboard
