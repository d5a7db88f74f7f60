#include "cli/bench/bench_lockstep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "cli/bench/bench_dashboard.hpp"
#include "cli/bench/bench_run.hpp"
#include "cli/bench/bench_stats.hpp"
#include "dashboard/foxglove_client.hpp"
#include "launch/process.hpp"

namespace doblab::bench {

using nlohmann::json;

namespace {
// 2 ms per sample is 20x the expected round trip; plus discovery.
double lockstep_bound(const Context& ctx) { return 30.0 + 2e-3 * static_cast<double>(ctx.lockstep_samples()); }
}  // namespace

json doblab_lockstep(Context& ctx, bool monitor, bool reliable_qos, const std::string& pki) {
  RunCase c;
  c.tag = std::string(pki.empty() ? "" : "secure-") + (monitor ? "lockstep-monitor" : "lockstep") +
          (reliable_qos ? "-reliable" : "");
  c.sets = {"mode=lockstep"};
  if (reliable_qos) c.sets.push_back("network.lockstep_qos=reliable");
  if (!pki.empty()) {
    c.sets.push_back("network.security.enabled=true");
    c.sets.push_back("network.security.pki_dir=" + pki);
  }
  c.monitor = monitor;
  c.duration = ctx.plan().lockstep_duration;
  c.run_bound = lockstep_bound(ctx);
  return doblab_run(ctx, c);
}

namespace {
// A lockstep run with the monitor serving a client that `while_running` attaches (the page, Foxglove).
RunCase lockstep_with_client(const Context& ctx, const std::string& tag, std::vector<std::string> extra) {
  RunCase c;
  c.tag = tag;
  c.sets = {"mode=lockstep"};
  c.monitor = true;
  c.duration = ctx.plan().lockstep_duration;
  c.run_bound = lockstep_bound(ctx);
  c.extra = std::move(extra);
  return c;
}
}  // namespace

json doblab_lockstep_dashboard(Context& ctx) {
  std::atomic<bool> never{false};
  RunCase c = lockstep_with_client(ctx, "lockstep-dashboard", {"--dashboard", "0", "--dashboard-linger", "0"});
  const double bound = c.run_bound;
  c.while_running = [&](const std::string& log) { return watch_dashboard(log, bound + 10, never).json(); };
  json r = doblab_run(ctx, c);
  if (r.contains("beside") && !r["beside"].value("connected", false)) {
    ctx.error("doblab lockstep-dashboard: the page client did not connect: " + r["beside"].value("error", ""));
  }
  return r;
}

namespace {
// The monitor's "foxglove at ws://…" in the launcher's log (it passes the nodes' lines on), "" until
// it is there.
std::string foxglove_url(const std::string& log) {
  const std::string text = cli::read_text_file(log);
  const std::string marker = "foxglove at ";
  const auto at = text.find(marker + "ws://");
  if (at == std::string::npos) return "";
  const auto end = text.find_first_of(" \n", at + marker.size());
  return end == std::string::npos ? "" : text.substr(at + marker.size(), end - at - marker.size());
}

json watch_foxglove(const std::string& log, double bound) {
  std::atomic<bool> never{false};
  std::string url;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(bound);
  while ((url = foxglove_url(log)).empty() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (url.empty()) return json{{"connected", false}, {"error", "no foxglove URL in " + log}};
  const double left = std::chrono::duration<double>(until - std::chrono::steady_clock::now()).count();
  const dashboard::FoxgloveProbeResult r = dashboard::probe_foxglove(url, std::max(1.0, left), never);
  return json{{"connected", r.connected}, {"channels", r.channels}, {"messages", r.messages}, {"bytes", r.bytes},
              {"closed_by_server", r.closed_by_server}, {"error", r.error}};
}
}  // namespace

json doblab_lockstep_foxglove(Context& ctx) {
  RunCase c = lockstep_with_client(ctx, "lockstep-foxglove", {"--foxglove", "0"});
  const double bound = c.run_bound;
  c.while_running = [&](const std::string& log) { return watch_foxglove(log, bound + 10); };
  json r = doblab_run(ctx, c);
  const json b = r.value("beside", json::object());
  if (!b.value("connected", false) || b.value("messages", 0) < r.value("samples", 0)) {
    ctx.error("doblab lockstep-foxglove: the Foxglove client got " + std::to_string(b.value("messages", 0)) + " messages for " +
              std::to_string(r.value("samples", 0)) + " samples: " + b.dump());
  }
  return r;
}

json lockstep_json(const std::vector<json>& reps) {
  std::vector<json> slim;
  for (const auto& r : reps) {
    json s = r;
    s.erase("controller");
    slim.push_back(s);
  }
  json j{{"steps_per_second", num_or_null(median_at(reps, "/steps_per_second"))}, {"repetitions", slim}};
  if (!reps.empty() && reps.front().contains("timing")) j["latency_us"] = median_pct(reps, "/timing/command_latency_us");
  return j;
}

}  // namespace doblab::bench
