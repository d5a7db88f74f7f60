// This unit compiles as C++17 (CMakeLists.txt): websocketpp 0.8 does not build as C++20.
#include "dashboard/foxglove_client.hpp"

#define ASIO_STANDALONE
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

namespace doblab::dashboard {

namespace {
using Client = websocketpp::client<websocketpp::config::asio_client>;

// The server's text messages: on "advertise", one subscription per channel.
void on_text(Client& c, websocketpp::connection_hdl h, const std::string& text, FoxgloveProbeResult& r) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object() || j.value("op", "") != "advertise" || !j["channels"].is_array()) return;
  nlohmann::json subs = nlohmann::json::array();
  for (const auto& ch : j["channels"]) subs.push_back({{"id", r.channels++}, {"channelId", ch.value("id", 0)}});
  websocketpp::lib::error_code ec;
  c.send(h, nlohmann::json{{"op", "subscribe"}, {"subscriptions", subs}}.dump(), websocketpp::frame::opcode::text, ec);
  if (ec) r.error = "subscribe: " + ec.message();
}
}  // namespace

FoxgloveProbeResult probe_foxglove(const std::string& url, double timeout_s, const std::atomic<bool>& stop) {
  FoxgloveProbeResult r;
  Client c;
  c.clear_access_channels(websocketpp::log::alevel::all);
  c.clear_error_channels(websocketpp::log::elevel::all);
  c.init_asio();
  std::atomic<bool> done{false}, closing{false};
  c.set_open_handler([&](websocketpp::connection_hdl) { r.connected = true; });
  c.set_message_handler([&](websocketpp::connection_hdl h, Client::message_ptr m) {
    if (m->get_opcode() == websocketpp::frame::opcode::text) {
      on_text(c, h, m->get_payload(), r);
    } else {
      ++r.messages;
      r.bytes += static_cast<std::int64_t>(m->get_payload().size());
    }
  });
  c.set_close_handler([&](websocketpp::connection_hdl) {
    r.closed_by_server = !closing;
    done = true;
  });
  c.set_fail_handler([&](websocketpp::connection_hdl h) {
    r.error = "connect: " + c.get_con_from_hdl(h)->get_ec().message();
    done = true;
  });
  websocketpp::lib::error_code ec;
  Client::connection_ptr con = c.get_connection(url, ec);
  if (ec) {
    r.error = url + ": " + ec.message();
    return r;
  }
  con->add_subprotocol("foxglove.websocket.v1");
  c.connect(con);
  std::thread io([&] { c.run(); });
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done && !stop && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!done) {
    closing = true;
    c.get_io_service().post([&] {
      websocketpp::lib::error_code close_ec;
      c.close(con->get_handle(), websocketpp::close::status::going_away, "", close_ec);
    });
    for (int i = 0; i < 100 && !done; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  c.stop();
  io.join();
  return r;
}

}  // namespace doblab::dashboard
