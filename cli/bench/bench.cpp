// doblab bench: doblab's loop measured side by side with a bare Fast DDS baseline
// (doblab-pingpong: same types, loopback profile and loop QoS) in the same invocation.
//
// Figures (each the median of >= 3 repetitions; within a repetition each doblab measurement runs
// next to its baseline, the order reversed on odd repetitions: A B | B A | A B ... so drift cancels):
//   baseline lockstep   ping-pong as fast as possible, reliable and best-effort: exchanges/s, RTT;
//   lockstep            `doblab run` (mode lockstep), plant.steps_per_second, with and without monitor;
//   security            the same with DDS Security (a PKI made by scripts/make-pki.sh in the temp
//                       dir) against the unsecured run and a secure bare ping-pong (--pki);
//   realtime            `doblab run` at 1, 2, 5, 10 kHz: latency percentiles, deadline-miss %,
//                       period jitter; the baseline's periodic ping-pong at the same period;
//   simulate / analyze  in process (core/runtime/simulator.hpp, core/analysis/analyzer.hpp), plus the
//                       wall time of `doblab analyze CONFIG --json` as a subprocess;
//   machine             CPU model, cores, kernel, load, scheduler policy obtained, timer slack.
// Every node runs through the real `doblab run` launcher; every DDS participant is on the loopback
// profile and on a domain derived from this process's pid. Every child is waited for with a time
// bound and killed by pid if it exceeds it. Temporary run directories are removed.
//
// This file: the options, the A B B A orchestration and the result's frame. The cases are in
// bench_baseline (bare ping-pong), bench_lockstep, bench_realtime (each a `doblab run`,
// bench_run), bench_inprocess (simulate, analyze) and bench_machine; bench_context holds what they
// share, bench_report the medians, ratios and targets, bench_table the Markdown.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/bench/bench_axes.hpp"
#include "cli/bench/bench_baseline.hpp"
#include "cli/bench/bench_context.hpp"
#include "cli/bench/bench_inprocess.hpp"
#include "cli/bench/bench_lockstep.hpp"
#include "cli/bench/bench_machine.hpp"
#include "cli/bench/bench_realtime.hpp"
#include "cli/bench/bench_report.hpp"
#include "cli/bench/bench_sweep.hpp"
#include "cli/bench/bench_table.hpp"
#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/base/utf8.hpp"
#include "core/base/install_layout.hpp"

namespace doblab::cli {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const char* kBenchHelp =
    "usage: doblab bench [--quick] [--out FILE.json] [--repetitions N] [--config CONFIG] [--domain N]\n"
    "                    [--only GROUP,...] [--rates HZ,...] [--profile]\n"
    "\n"
    "Measures doblab against a bare Fast DDS ping-pong (doblab-pingpong: the same generated types,\n"
    "loopback profile and loop QoS) in one invocation, and prints a Markdown table of the ratios\n"
    "doblab / baseline:\n"
    "  baseline   ping-pong lockstep rate and round trip, reliable and best-effort;\n"
    "  lockstep   `doblab run` samples/s (plant.steps_per_second), with and without the monitor;\n"
    "  security   the lockstep rate with DDS Security (docs/security.md) vs without, and vs a\n"
    "             secure bare ping-pong (same PKI, governance and QoS);\n"
    "  sessions   the ping-pong with doblab's session machinery (peer tags, partition, session\n"
    "             announcement and progress, trust checks) vs the same ping-pong bare: lockstep\n"
    "             rate and, at the highest rate, periodic overrun %;\n"
    "  realtime   `doblab run` at 1, 2, 5, 10 kHz: state->command latency p50/p90/p99/p99.9/max,\n"
    "             deadline-miss %, period jitter; the baseline's periodic overrun rate and RTT;\n"
    "  simulate   in-process samples/s with and without friction; analyze time;\n"
    "  machine    CPU, cores, kernel, load, scheduler policy obtained, timer slack.\n"
    "Each figure is the median of N repetitions run alternately with its baseline (A B B A ...).\n"
    "\n"
    "  --quick          small counts (lockstep 0.5 s simulated, realtime 0.5 s per rate); <= 60 s\n"
    "  --out FILE.json  write the full result (every repetition) as JSON\n"
    "  --repetitions N  repetitions per figure, N >= 3 (default 3)\n"
    "  --config CONFIG  scenario (default config/paper/fig6_regulation.yaml)\n"
    "  --domain N       doblab runs on DDS domain N, the baselines on N+1 (default: from the pid)\n"
    "  --only GROUPS    measure only these groups: lockstep, security, sessions, realtime,\n"
    "                   inprocess (simulate, analyze, sweep), axes (1-24 independent axes against\n"
    "                   the keyed ping-pong, lockstep and 1 kHz); default all\n"
    "  --rates HZ,...   realtime rates, each in [100, 20000] (default 1000,2000,5000,10000)\n"
    "  --profile        every doblab run also says where each node's threads spent the loop (on\n"
    "                   CPU user/kernel, runnable, asleep, context switches: doblab run --profile);\n"
    "                   the table shows the last repetition of the lockstep and realtime runs\n"
    "The full run (lockstep 2 s simulated; realtime 20 s at 1 kHz, 10 s at the other rates) takes\n"
    "about 6 minutes. Measurements are noisy while other work runs on the machine: see the load.\n"
    "Exit 0 ok, 1 a measurement failed (the JSON says which), 2 bad options.\n";

void on_bench_signal(int sig) { bench::g_interrupted = sig; }

// Runs every case: per repetition the lockstep group, then each rate's pair, each doblab
// measurement next to its baseline and the order reversed on odd repetitions (A B | B A | ...)
// so that drift cancels in the medians. rc: 0, 1 (a measurement failed: result["errors"]) or
// 130 (interrupted; the result is then incomplete).
json run_bench(bench::Context& ctx, int& rc) {
  using bench::Context;
  const bench::Plan& plan = ctx.plan();
  const auto t0 = std::chrono::steady_clock::now();
  json result;
  result["schema"] = "doblab-bench/1";
  result["quick"] = plan.quick;
  result["repetitions"] = plan.repetitions;
  result["config"] = ctx.config();
  result["pid"] = static_cast<long>(::getpid());
  result["temp_dir"] = ctx.temp_dir().string();
  result["domains"] = json{{"doblab", ctx.run_domain()}, {"baseline", ctx.base_domain()}};
  result["groups"] = json::array();
  for (const auto& g : bench::kGroups) {
    if (plan.runs(g)) result["groups"].push_back(g);
  }
  result["plan"] = json{{"lockstep_duration_s", plan.lockstep_duration},
                        {"lockstep_sample_time_s", ctx.scenario().sample_time},
                        {"lockstep_samples", ctx.lockstep_samples()},
                        {"realtime_duration_1khz_s", plan.realtime_duration_1khz},
                        {"realtime_duration_s", plan.realtime_duration},
                        {"rates_hz", plan.rates_hz}};
  result["machine"] = bench::machine_facts();
  result["started"] = bench::utc_now_iso();

  bench::Repetitions reps;
  const std::string& pki = ctx.pki();
  const auto& interrupted = bench::g_interrupted;
  for (int rep = 0; rep < plan.repetitions && !interrupted; ++rep) {
    const bool reverse = rep % 2 == 1;
    Context::progress("repetition " + std::to_string(rep + 1) + "/" + std::to_string(plan.repetitions));
    // lockstep group: reliable baseline | doblab (reliable QoS) | doblab (configured QoS) |
    // best-effort baseline | doblab (configured QoS) with monitor | with a dashboard client | with a
    // Foxglove client
    std::vector<std::function<void()>> steps;
    if (plan.runs("lockstep")) {
      steps = {[&] { reps.baseline_reliable.push_back(bench::baseline_lockstep(ctx, true)); },
               [&] { reps.no_monitor_reliable_qos.push_back(bench::doblab_lockstep(ctx, false, true)); },
               [&] { reps.no_monitor.push_back(bench::doblab_lockstep(ctx, false)); },
               [&] { reps.baseline_best_effort.push_back(bench::baseline_lockstep(ctx, false)); },
               [&] { reps.monitor.push_back(bench::doblab_lockstep(ctx, true)); },
               [&] { reps.dashboard.push_back(bench::doblab_lockstep_dashboard(ctx)); },
               [&] { reps.foxglove.push_back(bench::doblab_lockstep_foxglove(ctx)); }};
    }
    if (plan.runs("sessions")) {
      // The same ping-pong bare | with sessions, next to each other, three pairs (A B B A A B: a
      // pair takes ~2 s and single pairs scatter by 2x on a loaded machine). Both skip the first
      // tenth: the session's extra endpoints are still being discovered then (doblab's own
      // figures exclude discovery too).
      const bool rel = ctx.scenario().network.lockstep_qos == LockstepQos::reliable;
      const std::int64_t warm = std::max<std::int64_t>(100, ctx.lockstep_samples() / 10);
      for (int i = 0; i < 3; ++i) {
        std::vector<std::function<void()>> pair{
            [&, rel, warm] { reps.session_bare.push_back(bench::baseline_lockstep(ctx, rel, "", false, warm)); },
            [&, rel, warm] { reps.session_pingpong.push_back(bench::baseline_lockstep(ctx, rel, "", true, warm)); }};
        if (i % 2 == 1) std::reverse(pair.begin(), pair.end());
        steps.insert(steps.end(), pair.begin(), pair.end());
      }
      const int hz = plan.rates_hz.back();
      steps.push_back([&, hz] { reps.session_periodic_bare.push_back(bench::baseline_periodic(ctx, hz)); });
      steps.push_back([&, hz] { reps.session_periodic.push_back(bench::baseline_periodic(ctx, hz, true)); });
    }
    if (!pki.empty() && plan.runs("security")) {  // secure pair, next to each other: secure ping-pong | secure doblab
      steps.push_back([&] {
        reps.secure_baseline.push_back(bench::baseline_lockstep(ctx, bench::secure_baseline_reliable(ctx.scenario()), pki));
      });
      steps.push_back([&] { reps.secure_lockstep.push_back(bench::doblab_lockstep(ctx, false, false, pki)); });
    }
    if (reverse) std::reverse(steps.begin(), steps.end());
    for (auto& s : steps) {
      if (!interrupted) s();
    }
    for (int hz : plan.rates_hz) {
      if (!plan.runs("realtime")) break;
      std::vector<std::function<void()>> pair{
          [&] { reps.periodic[hz].push_back(bench::baseline_periodic(ctx, hz)); },
          [&] { reps.realtime[hz].push_back(bench::doblab_realtime(ctx, hz)); }};
      if (reverse) std::reverse(pair.begin(), pair.end());
      for (auto& s : pair) {
        if (!interrupted) s();
      }
    }
  }
  if (interrupted) {
    std::cerr << "doblab bench: interrupted\n";
    rc = 130;
    return result;
  }
  std::optional<bench::SweepThroughput> sweep;
  if (plan.runs("inprocess")) {
    Context::progress("simulate / analyze (in process)");
    result["simulate"] = bench::simulate_figures(ctx);
    result["simulate_arm"] = bench::arm_figures(ctx);
    result["mcap_export"] = bench::mcap_figures(ctx);
    result["analyze"] = bench::analyze_figures(ctx);
    Context::progress("sweep throughput (sweep points, 1 thread vs all cores)");
    sweep = bench::measure_sweep_throughput(ctx.config(), ctx.plan().quick || ctx.plan().tiny);
    result["sweep"] = sweep->json;
    for (const auto& e : sweep->errors) ctx.error(e);
  }

  if (plan.runs("axes") && !interrupted) {
    result["axes"] = bench::axes_figures(ctx);
    if (interrupted) {
      rc = 130;
      return result;
    }
  }
  bench::summarize(ctx, reps, result);
  for (const auto& t : result.value("axes", json::object()).value("targets", json::array())) result["targets"].push_back(t);
  if (result.contains("mcap_export") && result["mcap_export"]["samples_per_second"].is_number()) {
    const double rate = result["mcap_export"]["samples_per_second"].get<double>();
    result["targets"].push_back(json{{"name", "MCAP export, samples/s on one core"}, {"value", rate},
                                     {"target", ">= 1000000"}, {"met", rate >= 1e6}});
  }
  if (result.contains("simulate_arm")) {
    const double rate = result["simulate_arm"]["joint_samples_per_second"].get<double>();
    result["targets"].push_back(json{{"name", "simulate of the two-link arm, joint-samples/s"}, {"value", rate},
                                     {"target", ">= 500000"}, {"met", rate >= 500000.0}});
  }
  if (sweep) {
    result["targets"].push_back(json{{"name", "sweep scaling (all cores / 1 core)"}, {"value", sweep->json["scaling"]},
                                     {"target", ">= 0.8 x cores"}, {"met", sweep->json["met"]}});
  }
  result["errors"] = ctx.errors();
  result["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result["machine"]["load_average_end"] = bench::load_average();
  rc = ctx.errors().empty() ? 0 : 1;
  return result;
}

// "a,b,c" -> {a, b, c}; an empty item (a,,b or a trailing comma) is a usage error of `flag`.
std::vector<std::string> split_list(const std::string& flag, const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (char c : text + ",") {
    if (c != ',') {
      item += c;
      continue;
    }
    if (item.empty()) throw UsageError(flag + ": an empty item in '" + printable(text) + "' (expected NAME,NAME,...)");
    out.push_back(item);
    item.clear();
  }
  return out;
}

}  // namespace

int cmd_bench(const Args& args) {
  bench::Plan plan;
  std::optional<std::string> out;
  std::optional<int> reps;
  std::string config = doblab::data_file("config/paper/fig6_regulation.yaml");
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kBenchHelp;
      return 0;
    } else if (a == "--profile") {
      plan.profile = true;
    } else if (a == "--quick") {
      plan.quick = true;
    } else if (a == "--tiny") {  // hidden: the CI smoke test (schema only, figures meaningless)
      plan.tiny = true;
      plan.quick = true;
    } else if (a == "--out") {
      out = value();
      if (out->empty()) throw UsageError("--out needs a file name");
    } else if (a == "--repetitions") {
      reps = static_cast<int>(parse_integer(a, value(), 1, 1000));
    } else if (a == "--config") {
      config = value();
    } else if (a == "--only") {
      const std::string v = value();
      for (const auto& g : split_list(a, v)) {
        if (std::find(bench::kGroups.begin(), bench::kGroups.end(), g) == bench::kGroups.end()) {
          throw UsageError("--only: unknown group '" + g + "' (expected lockstep, security, sessions, realtime, inprocess, axes)");
        }
        plan.only.insert(g);
      }
      if (plan.only.empty()) throw UsageError("--only needs at least one group");
    } else if (a == "--rates") {
      const std::string v = value();
      std::vector<int> rates;
      for (const auto& r : split_list(a, v)) {
        const double hz = parse_double(a, r);
        if (hz != std::floor(hz) || hz < 100 || hz > 20000) throw UsageError("--rates: expected integers in [100, 20000] Hz, got '" + r + "'");
        rates.push_back(static_cast<int>(hz));
      }
      if (rates.empty()) throw UsageError("--rates needs at least one rate");
      std::sort(rates.begin(), rates.end());
      plan.rates_hz = rates;
    } else if (a == "--domain") {
      const std::string v = value();
      const double d = parse_double(a, v);
      if (d != std::floor(d) || d < 0 || d > 231) throw UsageError("--domain: expected an integer in [0, 231], got '" + v + "'");
      plan.domain = static_cast<int>(d);
    } else {
      throw UsageError("unknown option '" + a + "'");
    }
  }
  if (reps && *reps < 3 && !plan.tiny) {
    throw UsageError("--repetitions: every figure is a median of >= 3 repetitions, got " + std::to_string(*reps));
  }
  if (plan.tiny) {
    plan.repetitions = reps.value_or(1);
    plan.lockstep_duration = 0.05;
    plan.realtime_duration_1khz = plan.realtime_duration = 0.05;
    plan.simulate_repetitions = 1;
  } else if (plan.quick) {
    plan.repetitions = reps.value_or(3);
    plan.lockstep_duration = 0.5;
    plan.realtime_duration_1khz = plan.realtime_duration = 0.5;
    plan.simulate_repetitions = 3;
  } else {
    plan.repetitions = reps.value_or(3);
  }
  if (!fs::exists(config)) throw UsageError("--config: no such file '" + config + "'");

  struct sigaction sa {};
  sa.sa_handler = on_bench_signal;
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  int rc = 0;
  {
    bench::Context ctx(plan, config);
    const nlohmann::json result = run_bench(ctx, rc);
    if (rc != 130) {
      std::cout << bench::markdown_table(result);
      if (out) {
        const fs::path p(*out);
        if (p.has_parent_path()) fs::create_directories(p.parent_path());
        std::ofstream f(*out);
        if (!f) throw std::runtime_error("cannot write " + *out);
        f << result.dump(2) << "\n";
        std::cout << "\nwrote " << *out << "\n";
      }
    }
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  return rc;
}

}  // namespace doblab::cli
