#include "cli/bench/bench_axes.hpp"

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "cli/bench/bench_baseline.hpp"
#include "cli/bench/bench_run.hpp"
#include "cli/bench/bench_stats.hpp"

namespace doblab::bench {

using nlohmann::json;

namespace {

// N copies of one servo (the first joint of config/scenarios/six_axis_independent.yaml).
std::string axes_scenario(Context& ctx, int n) {
  const std::string path = (ctx.temp_dir() / ("axes-" + std::to_string(n) + ".yaml")).string();
  std::ofstream f(path);
  f << "name: bench-axes-" << n << "\nmode: lockstep\nduration: 1.0\nsample_time: 1.0e-3\n"
    << "robot: {model: independent, controller_processes: one}\naxes:\n";
  for (int i = 0; i < n; ++i) {
    f << "  - plant: {inertia: 0.003, torque_constant: 0.25}\n"
         "    controller: {alpha: 1.0, nominal_torque_constant: 0.25, dob: {bandwidth: 500.0}, pd: {kp: 900.0, kd: 60.0},"
         " reference: {type: smooth_step, amplitude: 0.5, time: 0.05, duration: 0.05}}\n";
  }
  return path;
}

double realtime_seconds(const Context& ctx) { return ctx.plan().tiny ? 0.05 : ctx.plan().quick ? 0.5 : 5.0; }

// The (sample, joint) pairs whose command missed its deadline, in % of all pairs.
std::optional<double> joint_miss_pct(const json& run) {
  if (!run.contains("axes")) return std::nullopt;
  double misses = 0, pairs = 0;
  for (const json& a : run["axes"]) {
    misses += a["timing"].value("deadline_misses", 0.0);
    pairs += static_cast<double>(run.value("samples", 0));
  }
  return pairs > 0 ? std::optional(100.0 * misses / pairs) : std::nullopt;
}

struct Row {
  int n = 0;
  std::vector<json> lockstep, keyed, realtime, periodic;
};

void measure(Context& ctx, Row& row, const std::string& config, bool reverse) {
  const double lockstep_s = ctx.plan().lockstep_duration;
  const auto samples = static_cast<std::int64_t>(std::llround(lockstep_s / 1e-3));
  std::vector<std::function<void()>> steps{
      [&] {
        RunCase c;
        c.tag = "axes-lockstep-" + std::to_string(row.n);
        c.config = config;
        c.monitor = false;  // as the single-axis lockstep rows and the ping-pong: no record
        c.duration = lockstep_s;
        c.run_bound = 30.0 + 2e-3 * static_cast<double>(samples) * row.n;
        row.lockstep.push_back(doblab_run(ctx, c));
      },
      [&] { row.keyed.push_back(baseline_keyed_lockstep(ctx, false, row.n, samples)); },
      [&] {
        RunCase c;
        c.tag = "axes-realtime-" + std::to_string(row.n);
        c.config = config;
        c.sets = {"mode=realtime"};
        c.duration = realtime_seconds(ctx);
        c.run_bound = 45.0 + 2 * c.duration;
        json r = doblab_run(ctx, c);
        if (const auto pct = joint_miss_pct(r)) r["joint_miss_pct"] = *pct;
        row.realtime.push_back(r);
      },
      [&] { row.periodic.push_back(baseline_keyed_periodic(ctx, 1000, row.n, realtime_seconds(ctx))); }};
  if (reverse) std::reverse(steps.begin(), steps.end());
  for (auto& s : steps) s();
}

json row_json(const Row& r) {
  const double d = median_at(r.lockstep, "/steps_per_second"), b = median_at(r.keyed, "/exchanges_per_second");
  const double dm = median_at(r.realtime, "/joint_miss_pct"), bm = median_at(r.periodic, "/instance_miss_pct");
  return json{{"axes", r.n},
              {"lockstep", {{"doblab_samples_per_second", num_or_null(d)},
                            {"keyed_pingpong_exchanges_per_second", num_or_null(b)},
                            {"ratio", num_or_null(ratio(d, b))}}},
              {"realtime_1khz", {{"doblab_joint_miss_pct", num_or_null(dm)},
                                 {"keyed_pingpong_instance_miss_pct", num_or_null(bm)},
                                 {"ratio", num_or_null(dm == 0.0 && bm == 0.0 ? 1.0 : ratio(dm, bm))}}},
              {"repetitions", {{"lockstep", r.lockstep}, {"keyed_pingpong", r.keyed}, {"realtime", r.realtime},
                               {"keyed_periodic", r.periodic}}}};
}

}  // namespace

json axes_figures(Context& ctx) {
  const std::vector<int> ns = ctx.plan().tiny ? std::vector<int>{1, 2} : std::vector<int>{1, 2, 6, 12, 24};
  std::vector<Row> rows;
  for (int n : ns) rows.push_back(Row{n, {}, {}, {}, {}});
  for (int rep = 0; rep < ctx.plan().repetitions && !g_interrupted; ++rep) {
    for (Row& row : rows) {
      Context::progress("axes: " + std::to_string(row.n) + " axes, repetition " + std::to_string(rep + 1));
      measure(ctx, row, axes_scenario(ctx, row.n), rep % 2 == 1);
    }
  }
  json table = json::array(), targets = json::array();
  bool lockstep_met = true;
  for (const Row& r : rows) {
    table.push_back(row_json(r));
    const json& l = table.back()["lockstep"]["ratio"];
    lockstep_met = lockstep_met && l.is_number() && l.get<double>() >= 0.8;
    if (r.n == 6) {
      const json& m = table.back()["realtime_1khz"]["ratio"];
      targets.push_back(json{{"name", "6 axes at 1 kHz: joint miss rate / keyed ping-pong's"}, {"value", m},
                             {"target", "<= 1.2"}, {"met", m.is_number() && m.get<double>() <= 1.2}});
    }
  }
  targets.push_back(json{{"name", "axes lockstep samples/s vs the keyed ping-pong, every N"},
                         {"target", ">= 0.8"}, {"met", lockstep_met}});
  return json{{"table", table}, {"targets", targets},
              {"note", "one controller process serves every axis (robot.controller_processes: one); realtime "
                       "figures at 1 kHz over " + std::to_string(realtime_seconds(ctx)) + " s per run"}};
}

}  // namespace doblab::bench
