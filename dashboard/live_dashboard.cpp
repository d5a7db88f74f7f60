#include "dashboard/live_dashboard.hpp"

#include <chrono>
#include <thread>

#include "dashboard/prediction.hpp"
#include "dashboard/replay.hpp"

namespace doblab::dashboard {

LiveDashboard::LiveDashboard(const std::string& http, const Scenario& s, const nlohmann::json& extra_meta,
                             FeedConfig config) {
  const auto [addr, port] = parse_http_address(http);
  nlohmann::json meta = scenario_meta(s);
  meta["command"] = "run";
  meta["live"] = true;
  if (extra_meta.is_object()) {
    for (const auto& [k, v] : extra_meta.items()) meta[k] = v;
  }
  try {
    nlohmann::json p = predicted_verdict(s);
    p["response"] = predicted_response(s, 4000);
    meta["prediction"] = p;
  } catch (const std::exception& e) {
    meta["prediction"] = {{"error", std::string("analysis failed: ") + e.what()}};
  }
  feed_ = std::make_unique<LiveFeed>(config);
  feed_->set_meta(meta);
  ServerOptions o;
  o.address = addr;
  o.port = port;
  server_ = std::make_unique<DashboardServer>(o);
  server_->attach_feed(feed_.get());
  server_->start();
  feed_->start();
}

LiveDashboard::~LiveDashboard() { finish(0.0); }

void LiveDashboard::finish(double linger_s) {
  if (finished_) return;
  finished_ = true;
  feed_->stop();
  if (linger_s > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(linger_s));
  server_->stop();
}

}  // namespace doblab::dashboard
