#include "cli/bench/bench_lockstep.hpp"

#include <atomic>

#include "cli/bench/bench_dashboard.hpp"
#include "cli/bench/bench_run.hpp"
#include "cli/bench/bench_stats.hpp"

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

json doblab_lockstep_dashboard(Context& ctx) {
  const double bound = lockstep_bound(ctx);
  std::atomic<bool> never{false};
  RunCase c;
  c.tag = "lockstep-dashboard";
  c.sets = {"mode=lockstep"};
  c.monitor = true;
  c.duration = ctx.plan().lockstep_duration;
  c.run_bound = bound;
  c.extra = {"--dashboard", "0"};
  c.while_running = [&](const std::string& log) { return watch_dashboard(log, bound + 10, never).json(); };
  json r = doblab_run(ctx, c);
  if (r.contains("beside") && !r["beside"].value("connected", false)) {
    ctx.error("doblab lockstep-dashboard: the page client did not connect: " + r["beside"].value("error", ""));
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
