// A reader of a Foxglove WebSocket server (foxglove.websocket.v1), for `doblab bench`'s
// "a connected Foxglove client" figure: connects, subscribes to every channel the server
// advertises, reads every Message Data frame as fast as it comes (as Foxglove does) and counts
// them. Debian's websocketpp client; like the server, its one unit compiles as C++17.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

namespace doblab::dashboard {

struct FoxgloveProbeResult {
  bool connected = false;
  std::int64_t channels = 0;  // advertised and subscribed
  std::int64_t messages = 0;  // Message Data frames received
  std::int64_t bytes = 0;
  bool closed_by_server = false;
  std::string error;
};

// Reads ws://HOST:PORT/ until the server closes, `stop` is set or `timeout_s` passes.
FoxgloveProbeResult probe_foxglove(const std::string& url, double timeout_s, const std::atomic<bool>& stop);

}  // namespace doblab::dashboard
