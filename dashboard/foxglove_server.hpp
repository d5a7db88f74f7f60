// FoxgloveServer: a run's samples and events, live, over the Foxglove WebSocket protocol
// (subprotocol foxglove.websocket.v1; docs/interop.md), for Foxglove and any client of the
// protocol. Per client:
//   on connect   serverInfo (no capabilities: read-only — no client publish, services or
//                parameters), then advertise of the MCAP export's channels (one vocabulary:
//                core/rundir/mcap_export.hpp): /doblab/plant and /doblab/controller per joint
//                (/doblab/joint<i>/… for several axes) and /doblab/events, JSON with JSON Schema;
//   subscribe / unsubscribe (JSON); every sample's messages go as Message Data (binary: opcode 1,
//                subscription id u32 LE, log time u64 LE = t_k in ns, the JSON) to the clients
//                subscribed to its channel, in k order.
// The producer (the monitor's loop) only pushes into a bounded lock-free ring (full: the sample is
// counted in `overflow` and dropped) and never waits; the server's own thread drains it every
// 10 ms. A client whose unsent bytes exceed max_client_bytes (it does not read fast enough) is
// closed: the slowest client is dropped, never the loop or the other clients. A text message that
// is not a JSON object with a known op, a binary message, or one over 64 KiB closes that client
// only. Bound to 127.0.0.1 unless told; at most max_clients clients (more are refused).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace doblab::dashboard {

// One joint's sample as the feed carries it (the fields of trajectory.csv's row: the header stays
// free of core's headers, because the WebSocket library's unit compiles as C++17).
struct FoxgloveSample {
  std::size_t axis = 0;
  std::int64_t k = 0;
  double t = 0, q_ref = 0, q = 0, qdot = 0, current = 0, tau_dis = 0, tau_dis_hat = 0, current_applied = 0, qdd_des = 0,
         q_meas = 0, v_meas = 0;
};
// Its two messages, /doblab/plant's and /doblab/controller's, as the MCAP export writes them
// (dashboard/foxglove_messages.cpp over core/rundir/mcap_export.hpp).
void foxglove_messages(const FoxgloveSample& s, std::string& plant, std::string& controller);

class FoxgloveServer {
 public:
  struct Options {
    std::string address = "127.0.0.1";
    int port = 0;  // 0: any free port
    std::size_t axes = 1;
    std::size_t max_client_bytes = 1u << 20;
    std::size_t max_clients = 8;
    // SO_SNDBUF of the accepted sockets (0: the system's): small, so that a client that stops
    // reading fills max_client_bytes (the bound that drops it) within seconds, not the kernel's MBs.
    int sndbuf = 64 * 1024;
  };
  explicit FoxgloveServer(Options o);
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  // Binds and serves on its own thread; returns the port. Throws std::runtime_error naming the
  // address when it cannot bind.
  int start();
  std::string url() const;  // ws://ADDR:PORT/

  // Producer side (one thread): a joint's row as it is written, an events.jsonl line.
  void push(const FoxgloveSample& s);
  void push_event(const std::string& line, double t);

  // Sends what is queued, closes every client and stops (idempotent).
  void finish();
  std::int64_t overflow() const;
  std::int64_t clients_dropped() const;  // closed for reading too slowly or sending bad input

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace doblab::dashboard
