// The dashboard's cost in `doblab bench` (docs/design.md §9): a lockstep run whose
// monitor serves the live page (`doblab run --dashboard 0`) with one page client attached, against
// the same run with the monitor alone. The client is a plain HTTP/1.1 reader of the page's
// Server-Sent Events stream (/api/live) that reads everything as fast as it comes, as a browser
// tab does; it finds the URL in the launcher's log ("dashboard at http://127.0.0.1:PORT/").
#pragma once

#include <atomic>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace doblab::bench {

struct DashboardClientResult {
  bool connected = false;
  std::int64_t bytes = 0;
  std::int64_t sample_messages = 0;  // "event: samples" messages received
  bool ended = false;                // the stream's "end" message came
  std::string error;
  nlohmann::json json() const;
};

// Polls `launcher_log` for the dashboard URL, connects, reads the stream until it ends, `stop`
// is set or `timeout_s` passes.
DashboardClientResult watch_dashboard(const std::string& launcher_log, double timeout_s, const std::atomic<bool>& stop);

}  // namespace doblab::bench
