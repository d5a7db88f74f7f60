// LiveDashboard: what a monitor needs to serve the live page (`doblab-monitor --http [ADDR:]PORT`):
// a LiveFeed on its own thread, a DashboardServer on its own threads, and the run's metadata with
// the prediction (predicted_verdict, predicted_response) computed once at start. The monitor's
// receive loop only calls feed().push_*: lock-free, never blocking (live_feed.hpp).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/scenario/scenario.hpp"
#include "dashboard/live_feed.hpp"
#include "dashboard/server.hpp"

namespace doblab::dashboard {

class LiveDashboard {
 public:
  // `http` is "[ADDR:]PORT" (127.0.0.1 when ADDR is omitted). Throws std::invalid_argument for a
  // malformed address and std::runtime_error when it cannot be bound.
  LiveDashboard(const std::string& http, const Scenario& s, const nlohmann::json& extra_meta = {},
                FeedConfig config = {});
  ~LiveDashboard();

  LiveFeed& feed() { return *feed_; }
  std::string url() const { return server_->url(); }

  // End of run: the newest sample, the final stats and "end" go out; the server stays up for
  // `linger_s` so that the pages receive them, then stops.
  void finish(double linger_s = 1.0);

 private:
  std::unique_ptr<LiveFeed> feed_;
  std::unique_ptr<DashboardServer> server_;
  bool finished_ = false;
};

}  // namespace doblab::dashboard
