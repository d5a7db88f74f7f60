#include "cli/bench/bench_report.hpp"

#include <cmath>
#include <optional>
#include <string>

#include "cli/bench/bench_baseline.hpp"
#include "cli/bench/bench_lockstep.hpp"
#include "cli/bench/bench_realtime.hpp"
#include "cli/bench/bench_stats.hpp"

namespace doblab::bench {

using nlohmann::json;

namespace {

// 1 - with/without: the share of the rate a component costs; NaN when either is missing.
double cost(double with, double without) {
  const double r = ratio(with, without);
  return std::isfinite(r) ? 1.0 - r : std::nan("");
}

json targets(const json& ratios, const json& rts) {
  json t = json::array();
  auto add = [&](const std::string& name, const json& value, const std::string& target, std::optional<bool> met) {
    t.push_back(json{{"name", name}, {"value", value}, {"target", target}, {"met", met ? json(*met) : json(nullptr)}});
  };
  auto le = [](const json& v, double x) -> std::optional<bool> {
    if (!v.is_number()) return std::nullopt;
    return v.get<double>() <= x;
  };
  auto ge = [](const json& v, double x) -> std::optional<bool> {
    if (!v.is_number()) return std::nullopt;
    return v.get<double>() >= x;
  };
  add("lockstep rate / reliable baseline rate", ratios["lockstep_vs_reliable"], ">= 0.8",
      ge(ratios["lockstep_vs_reliable"], 0.8));
  add("lockstep rate / best-effort baseline rate (aim)", ratios["lockstep_vs_best_effort"], ">= 0.9",
      ge(ratios["lockstep_vs_best_effort"], 0.9));
  add("monitor cost (1 - with/without)", ratios["monitor_cost"], "<= 0.05", le(ratios["monitor_cost"], 0.05));
  add("secure lockstep rate / secure ping-pong rate", ratios["secure_lockstep_vs_secure_pingpong"], ">= 0.9",
      ge(ratios["secure_lockstep_vs_secure_pingpong"], 0.9));
  add("dashboard cost (1 - with a page client/monitor alone)", ratios["dashboard_cost"], "<= 0.05",
      le(ratios["dashboard_cost"], 0.05));
  add("Foxglove client cost (1 - with a Foxglove client/monitor alone)", ratios["foxglove_cost"], "<= 0.02",
      le(ratios["foxglove_cost"], 0.02));
  add("sessions cost (1 - ping-pong with sessions/bare)", ratios["sessions_cost"], "<= 0.02",
      le(ratios["sessions_cost"], 0.02));
  for (const auto& r : rts) {
    const int hz = r["rate_hz"].get<int>();
    const std::string k = std::to_string(hz / 1000) + " kHz";
    if (hz == 1000 || hz == 10000) {
      add("realtime " + k + " p99 / baseline RTT p99", r["ratios"]["p99"], "<= 1.3", le(r["ratios"]["p99"], 1.3));
    }
    if (hz == 1000) {
      add("realtime 1 kHz deadline misses (all repetitions)", r["doblab"]["deadline_misses_total"], "== 0",
          le(r["doblab"]["deadline_misses_total"], 0.0));
    }
    if (hz == 10000) {
      add("realtime 10 kHz miss % / baseline overrun %", r["ratios"]["miss_vs_overrun"], "<= 1.5",
          le(r["ratios"]["miss_vs_overrun"], 1.5));
    }
  }
  return t;
}

}  // namespace

void summarize(const Context& ctx, const Repetitions& reps, json& result) {
  json base;
  base["lockstep"]["reliable"] = lockstep_baseline_json(reps.baseline_reliable);
  base["lockstep"]["best_effort"] = lockstep_baseline_json(reps.baseline_best_effort);
  json lock;
  lock["lockstep_qos"] = to_string(ctx.scenario().network.lockstep_qos);
  lock["no_monitor"] = lockstep_json(reps.no_monitor);
  lock["no_monitor_reliable_qos"] = lockstep_json(reps.no_monitor_reliable_qos);
  lock["monitor"] = lockstep_json(reps.monitor);
  lock["monitor_dashboard_client"] = lockstep_json(reps.dashboard);  // the monitor serving a connected page
  lock["monitor_foxglove_client"] = lockstep_json(reps.foxglove);    // the monitor feeding a Foxglove client
  result["security"] = json{{"pki", ctx.pki().empty() ? json(nullptr) : json("scripts/make-pki.sh in the temp dir")},
                            {"baseline_qos", secure_baseline_reliable(ctx.scenario()) ? "reliable" : "best_effort"},
                            {"lockstep", lockstep_json(reps.secure_lockstep)},
                            {"baseline", lockstep_baseline_json(reps.secure_baseline)}};
  const std::vector<json> none;
  auto at = [&](const std::map<int, std::vector<json>>& m, int hz) -> const std::vector<json>& {
    const auto it = m.find(hz);
    return it == m.end() ? none : it->second;
  };
  result["sessions"] = json{{"qos", to_string(ctx.scenario().network.lockstep_qos)},
                            {"lockstep_bare", lockstep_baseline_json(reps.session_bare)},
                            {"lockstep_sessions", lockstep_baseline_json(reps.session_pingpong)},
                            {"periodic_rate_hz", ctx.plan().rates_hz.back()},
                            {"periodic_bare", realtime_json(ctx, ctx.plan().rates_hz.back(), {}, reps.session_periodic_bare)["baseline"]},
                            {"periodic_sessions", realtime_json(ctx, ctx.plan().rates_hz.back(), {}, reps.session_periodic)["baseline"]}};
  json rts = json::array();
  for (int hz : ctx.plan().rates_hz) {
    if (ctx.plan().runs("realtime")) rts.push_back(realtime_json(ctx, hz, at(reps.realtime, hz), at(reps.periodic, hz)));
  }
  base["periodic"] = json::array();
  for (const auto& r : rts) base["periodic"].push_back(json{{"rate_hz", r["rate_hz"]}, {"figures", r["baseline"]}});
  result["baseline"] = base;
  result["lockstep"] = lock;
  result["realtime"] = rts;

  const double r_nomon = median_at(reps.no_monitor, "/steps_per_second");
  const double r_mon = median_at(reps.monitor, "/steps_per_second");
  const double r_nomon_rel = median_at(reps.no_monitor_reliable_qos, "/steps_per_second");
  const double r_dash = median_at(reps.dashboard, "/steps_per_second");
  const double r_fox = median_at(reps.foxglove, "/steps_per_second");
  const double r_sec = median_at(reps.secure_lockstep, "/steps_per_second");
  const double r_rel = median_at(reps.baseline_reliable, "/exchanges_per_second");
  const double r_be = median_at(reps.baseline_best_effort, "/exchanges_per_second");
  json ratios{{"lockstep_vs_reliable", num_or_null(ratio(r_nomon, r_rel))},
              {"lockstep_vs_best_effort", num_or_null(ratio(r_nomon, r_be))},
              {"lockstep_reliable_qos_vs_reliable", num_or_null(ratio(r_nomon_rel, r_rel))},
              {"lockstep_with_monitor_vs_reliable", num_or_null(ratio(r_mon, r_rel))},
              {"secure_lockstep_vs_lockstep", num_or_null(ratio(r_sec, r_nomon))},
              {"secure_lockstep_vs_secure_pingpong",
               num_or_null(ratio(r_sec, median_at(reps.secure_baseline, "/exchanges_per_second")))},
              {"monitor_cost", num_or_null(cost(r_mon, r_nomon))},
              {"dashboard_vs_monitor", num_or_null(ratio(r_dash, r_mon))},
              {"dashboard_cost", num_or_null(cost(r_dash, r_mon))},
              {"foxglove_cost", num_or_null(cost(r_fox, r_mon))},
              {"sessions_cost", num_or_null(cost(median_at(reps.session_pingpong, "/exchanges_per_second"),
                                                 median_at(reps.session_bare, "/exchanges_per_second")))},
              // The round trip is robust where the rate is not: on a loaded machine a few lost
              // best-effort samples (2 ms resend each) dominate a 1 s rate.
              {"sessions_rtt_p50_vs_bare", num_or_null(ratio(median_at(reps.session_pingpong, "/rtt_us/p50"),
                                                             median_at(reps.session_bare, "/rtt_us/p50")))},
              {"sessions_periodic_overrun_vs_bare",
               num_or_null(ratio(median_at(reps.session_periodic, "/overrun_pct"),
                                 median_at(reps.session_periodic_bare, "/overrun_pct")))}};
  for (const auto& r : rts) {
    const std::string hz = std::to_string(r["rate_hz"].get<int>());
    ratios["realtime_" + hz + "hz_p99_vs_baseline"] = r["ratios"]["p99"];
    ratios["realtime_" + hz + "hz_miss_vs_baseline_overrun"] = r["ratios"]["miss_vs_overrun"];
  }
  result["ratios"] = ratios;
  result["targets"] = targets(ratios, rts);
}

}  // namespace doblab::bench
