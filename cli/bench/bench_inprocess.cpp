#include "cli/bench/bench_inprocess.hpp"

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "cli/bench/bench_stats.hpp"
#include "cli/commands.hpp"
#include "core/analysis/analyzer.hpp"
#include "core/scenario/config.hpp"
#include "core/rundir/mcap_export.hpp"
#include "core/runtime/robot_simulator.hpp"
#include "core/runtime/simulator.hpp"

namespace doblab::bench {

using nlohmann::json;

json simulate_figures(const Context& ctx) {
  json out;
  for (const bool friction : {true, false}) {
    std::vector<std::string> o{"duration=1.0"};
    if (!friction) {
      o.push_back("plant.disturbance.friction.coulomb=0");
      o.push_back("plant.disturbance.friction.viscous=0");
    }
    const Scenario s = load_scenario(ctx.config(), o);
    std::vector<double> rates, secs;
    for (int i = 0; i < ctx.plan().simulate_repetitions; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const SimulationResult r = simulate(s, false);
      const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      secs.push_back(dt);
      rates.push_back(static_cast<double>(s.samples()) / dt);
      (void)r;
    }
    out[friction ? "with_friction" : "without_friction"] =
        json{{"samples", s.samples()}, {"samples_per_second", median(rates)}, {"seconds", median(secs)},
             {"repetitions", ctx.plan().simulate_repetitions}};
  }
  return out;
}

json arm_figures(const Context& ctx) {
  // 1 s as shipped (--tiny), else 10 s; its expectations stay within either
  const Scenario s = load_scenario("arm_gravity_hold", ctx.plan().tiny ? std::vector<std::string>{} : std::vector<std::string>{"duration=10.0"});
  std::vector<double> rates, secs;
  const double joint_samples = static_cast<double>(s.samples() * static_cast<std::int64_t>(s.axes.size()));
  for (int i = 0; i < ctx.plan().simulate_repetitions; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const RobotSimulation r = simulate_robot(s, nullptr);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    secs.push_back(dt);
    rates.push_back(joint_samples / dt);
    (void)r;
  }
  return json{{"samples", s.samples()},
              {"joints", s.axes.size()},
              {"joint_samples_per_second", median(rates)},
              {"seconds", median(secs)},
              {"repetitions", ctx.plan().simulate_repetitions}};
}

json mcap_figures(Context& ctx) {
  const std::string dir = ctx.fresh_dir("mcap-run");
  const std::string seconds = ctx.plan().tiny ? "0.05" : "10.0";  // 100 000 samples at fig6's T_s: the fixed costs amortised
  const pid_t p = cli::spawn_process(ctx.doblab(), {"simulate", ctx.config(), "--out", dir, "--set", "duration=" + seconds},
                                     "/dev/null", "/dev/null");
  if (!Context::wait(p, 120).ok()) {
    ctx.error("doblab simulate for the MCAP export failed");
    return json{{"samples_per_second", nullptr}};
  }
  std::vector<double> rates;
  std::int64_t samples = 0;
  for (int i = 0; i < std::max(3, ctx.plan().repetitions); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string note;
    samples = cli::export_run_mcap(dir, dir + "/run.mcap", "", note).samples;
    rates.push_back(static_cast<double>(samples) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return json{{"samples", samples}, {"samples_per_second", median(rates)},
              {"note", "doblab export RUN_DIR --mcap in process, one thread: read trajectory.csv, the predicted response "
                       "(a simulate of the linear model), write the MCAP"}};
}

json analyze_figures(Context& ctx) {
  std::vector<double> in_ms, sub_ms;
  const Scenario s = load_scenario(ctx.config());
  for (int i = 0; i < std::max(3, ctx.plan().repetitions); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const analysis::AnalysisResult r = analysis::analyze(s);
    in_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    (void)r;
  }
  bool sub_ok = true;
  for (int i = 0; i < 3 && sub_ok; ++i) {
    const pid_t p = cli::spawn_process(ctx.doblab(), {"analyze", ctx.config(), "--json"}, "/dev/null", "/dev/null");
    const cli::ChildExit f = Context::wait(p, 120);
    sub_ok = f.ok();
    if (sub_ok) sub_ms.push_back(f.seconds * 1e3);
  }
  if (!sub_ok) ctx.error("doblab analyze --json as a subprocess failed");
  return json{{"in_process_ms", num_or_null(median(in_ms))},
              {"subprocess_ms", sub_ok ? num_or_null(median(sub_ms)) : json(nullptr)},
              {"note", "subprocess_ms = wall time of `doblab analyze CONFIG --json` (process start, YAML, JSON)"}};
}

}  // namespace doblab::bench
