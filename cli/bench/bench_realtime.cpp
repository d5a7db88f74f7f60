#include "cli/bench/bench_realtime.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "cli/bench/bench_run.hpp"
#include "cli/bench/bench_stats.hpp"

namespace doblab::bench {

using nlohmann::json;

namespace {
// A node's loop thread's involuntary context switches over the run (its end record), or null.
json loop_preempted(const json& r, const char* node) {
  if (!r.contains(node) || !r[node].is_object() || !r[node].contains("loop_context_switches")) return nullptr;
  return r[node]["loop_context_switches"].value("involuntary", json(nullptr));
}
}  // namespace

json doblab_realtime(Context& ctx, int hz) {
  char ts[32];
  std::snprintf(ts, sizeof ts, "%.9g", 1.0 / hz);
  RunCase c;
  c.tag = "realtime-" + std::to_string(hz);
  c.sets = {"mode=realtime", std::string("sample_time=") + ts};
  c.monitor = true;
  c.duration = ctx.realtime_duration(hz);
  c.run_bound = 45.0 + 2 * c.duration;
  json r = doblab_run(ctx, c);
  if (r.contains("timing")) {
    const json& t = r["timing"];
    r["figures"] = json{{"latency_us", t["command_latency_us"]},
                        {"deadline_miss_pct", t["deadline_miss_pct"]},
                        {"deadline_misses", t["deadline_misses"]},
                        {"wake_latency_us", t["plant_period_error_us"]},
                        {"controller_period_error_us", t["controller_period_error_us"]},
                        {"controller_jitter_rms_us",
                         r.contains("controller") && r["controller"].is_object()
                             ? json(r["controller"].value("period_jitter_rms_ns", 0.0) / 1e3)
                             : json(nullptr)},
                        {"overruns", r["plant"].value("overruns", 0)},
                        {"loop_involuntary_switches", loop_preempted(r, "plant")},
                        {"controller_loop_involuntary_switches", loop_preempted(r, "controller")}};
  }
  return r;
}

json realtime_json(const Context& ctx, int hz, const std::vector<json>& rt, const std::vector<json>& per) {
  json d;
  d["latency_us"] = median_pct(rt, "/figures/latency_us");
  d["deadline_miss_pct"] = num_or_null(median_at(rt, "/figures/deadline_miss_pct"));
  d["deadline_misses_total"] = num_or_null(sum_at(rt, "/figures/deadline_misses"));
  d["samples_total"] = num_or_null(sum_at(rt, "/samples"));
  d["wake_latency_us"] = median_pct(rt, "/figures/wake_latency_us");
  d["controller_jitter_rms_us"] = num_or_null(median_at(rt, "/figures/controller_jitter_rms_us"));
  d["overruns_total"] = num_or_null(sum_at(rt, "/figures/overruns"));
  d["loop_involuntary_switches"] = num_or_null(median_at(rt, "/figures/loop_involuntary_switches"));
  d["controller_loop_involuntary_switches"] = num_or_null(median_at(rt, "/figures/controller_loop_involuntary_switches"));
  d["controller_period_error_us"] = median_pct(rt, "/figures/controller_period_error_us");
  json b;
  b["rtt_us"] = median_pct(per, "/rtt_us");
  b["rtt_from_send_us"] = median_pct(per, "/rtt_from_send_us");
  b["overrun_pct"] = num_or_null(median_at(per, "/overrun_pct"));
  b["overruns_total"] = num_or_null(sum_at(per, "/overruns"));
  b["periods_total"] = num_or_null(sum_at(per, "/periods"));
  b["wake_latency_us"] = median_pct(per, "/wake_latency_us");
  const double miss = d["deadline_miss_pct"].is_number() ? d["deadline_miss_pct"].get<double>() : std::nan("");
  const double over = b["overrun_pct"].is_number() ? b["overrun_pct"].get<double>() : std::nan("");
  // Both zero: doblab misses no more than the middleware alone; report 1.
  const double mr = (miss == 0.0 && over == 0.0) ? 1.0 : ratio(miss, over);
  json ratios{{"p50", num_or_null(ratio(median_at(rt, "/figures/latency_us/p50"), median_at(per, "/rtt_us/p50")))},
              {"p99", num_or_null(ratio(median_at(rt, "/figures/latency_us/p99"), median_at(per, "/rtt_us/p99")))},
              {"miss_vs_overrun", num_or_null(mr)}};
  std::vector<json> rt_slim;
  for (const auto& r : rt) {
    json s = r;
    s.erase("timing");
    s.erase("controller");
    rt_slim.push_back(s);
  }
  return json{{"rate_hz", hz},
              {"period_s", 1.0 / hz},
              {"duration_s", ctx.realtime_duration(hz)},
              {"doblab", d},
              {"baseline", b},
              {"ratios", ratios},
              {"repetitions", json{{"doblab", rt_slim}, {"baseline", per}}}};
}

}  // namespace doblab::bench
