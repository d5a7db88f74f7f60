// doblab bench (issue 5): doblab's loop measured side by side with a bare Fast DDS baseline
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
//   simulate / analyze  in process (core/simulator.hpp, core/analysis/analyzer.hpp), plus the
//                       wall time of `doblab analyze CONFIG --json` as a subprocess;
//   machine             CPU model, cores, kernel, load, scheduler policy obtained, timer slack.
// Every node runs through the real `doblab run` launcher; every DDS participant is on the loopback
// profile and on a domain derived from this process's pid. Every child is waited for with a time
// bound and killed by pid if it exceeds it. Temporary run directories are removed.
#include <signal.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "cli/process.hpp"
#include "core/analysis/analyzer.hpp"
#include "core/config.hpp"
#include "core/install_layout.hpp"
#include "core/simulator.hpp"
#include "cli/bench_dashboard.hpp"
#include "cli/bench_sweep.hpp"

namespace doblab::cli {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const char* kBenchHelp =
    "usage: doblab bench [--quick] [--out FILE.json] [--repetitions N] [--config CONFIG] [--domain N]\n"
    "\n"
    "Measures doblab against a bare Fast DDS ping-pong (doblab-pingpong: the same generated types,\n"
    "loopback profile and loop QoS) in one invocation, and prints a Markdown table of the ratios\n"
    "doblab / baseline:\n"
    "  baseline   ping-pong lockstep rate and round trip, reliable and best-effort;\n"
    "  lockstep   `doblab run` samples/s (plant.steps_per_second), with and without the monitor;\n"
    "  security   the lockstep rate with DDS Security (docs/security.md) vs without, and vs a\n"
    "             secure bare ping-pong (same PKI, governance and QoS);\n"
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
    "The full run (lockstep 2 s simulated; realtime 20 s at 1 kHz, 10 s at the other rates) takes\n"
    "about 6 minutes. Measurements are noisy while other work runs on the machine: see the load.\n"
    "Exit 0 ok, 1 a measurement failed (the JSON says which), 2 bad options.\n";

std::atomic<int> g_interrupted{0};
void on_bench_signal(int sig) { g_interrupted = sig; }

// ---------------------------------------------------------------- processes
struct Spawned {
  pid_t pid = -1;
};

Spawned spawn_process(const std::string& exe, const std::vector<std::string>& args, const std::string& out_path,
                      const std::string& err_path) {
  return {cli::spawn_process(exe, args, out_path, err_path)};
}

struct Finished {
  int exit_code = -1;
  bool timed_out = false;
  bool interrupted = false;
  double seconds = 0.0;
  bool ok() const { return exit_code == 0 && !timed_out && !interrupted; }
  std::string describe() const {
    if (interrupted) return "interrupted";
    if (timed_out) return "exceeded its time bound and was killed";
    if (exit_code < 0) return "killed by a signal";
    return "exit code " + std::to_string(exit_code);
  }
};

// Waits for p at most timeout_s; then (or when interrupted) SIGTERM, SIGKILL 5 s later; reaps it.
Finished wait_process(const Spawned& p, double timeout_s) {
  Finished f;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  int status = 0;
  bool signalled = false;
  double kill_at = 0.0;
  while (true) {
    const pid_t r = ::waitpid(p.pid, &status, WNOHANG);
    if (r == p.pid) break;
    if (r < 0 && errno != EINTR) break;
    const double t = elapsed();
    if (!signalled && (t > timeout_s || g_interrupted.load())) {
      f.interrupted = g_interrupted.load() != 0;
      f.timed_out = !f.interrupted;
      ::kill(p.pid, SIGTERM);
      signalled = true;
      kill_at = t + 5.0;
    } else if (signalled && t > kill_at) {
      ::kill(p.pid, SIGKILL);
      kill_at = t + 3600.0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  f.seconds = elapsed();
  if (WIFEXITED(status)) f.exit_code = WEXITSTATUS(status);
  return f;
}

std::string tail_of(const std::string& path, std::size_t n = 600) { return tail_of_file(path, n); }

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("doblab-bench-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

std::string bin_dir() { return doblab::bin_dir().string(); }  // nodes and ping-pong are siblings

// ---------------------------------------------------------------- statistics
double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// Median over repetitions of the number at `ptr` (JSON pointer) in each repetition's result.
double median_at(const std::vector<json>& reps, const std::string& ptr) {
  std::vector<double> v;
  const json::json_pointer p(ptr);
  for (const auto& r : reps) {
    if (r.contains(p) && r.at(p).is_number()) v.push_back(r.at(p).get<double>());
  }
  return median(v);
}

double sum_at(const std::vector<json>& reps, const std::string& ptr) {
  double s = 0.0;
  bool any = false;
  const json::json_pointer p(ptr);
  for (const auto& r : reps) {
    if (r.contains(p) && r.at(p).is_number()) {
      s += r.at(p).get<double>();
      any = true;
    }
  }
  return any ? s : std::nan("");
}

double ratio(double a, double b) { return (std::isfinite(a) && std::isfinite(b) && b != 0.0) ? a / b : std::nan(""); }

const std::vector<std::string> kPctKeys{"p50", "p90", "p99", "p99_9", "max"};

json median_pct(const std::vector<json>& reps, const std::string& ptr) {
  json j;
  for (const auto& k : kPctKeys) j[k] = num_or_null(median_at(reps, ptr + "/" + k));
  return j;
}

// ---------------------------------------------------------------- the plan
struct Plan {
  bool quick = false;
  bool tiny = false;
  int repetitions = 3;
  double lockstep_duration = 2.0;  // simulated s at the scenario's T_s
  double realtime_duration_1khz = 20.0;
  double realtime_duration = 10.0;  // 2, 5, 10 kHz
  std::vector<int> rates_hz{1000, 2000, 5000, 10000};
  int simulate_repetitions = 5;
  std::optional<int> domain;  // doblab's domain (baselines on +1); default from the pid
};

// ---------------------------------------------------------------- the bench
class Bench {
 public:
  Bench(Plan plan, std::string config) : plan_(std::move(plan)), config_(std::move(config)) {
    bins_ = bin_dir();
    doblab_ = bins_ + "/doblab";
    pingpong_ = bins_ + "/doblab-pingpong";
    for (const auto& exe : {doblab_, pingpong_, bins_ + "/doblab-plant", bins_ + "/doblab-controller",
                            bins_ + "/doblab-monitor"}) {
      if (!fs::exists(exe)) throw std::runtime_error("doblab bench: " + exe + " not found (build it first)");
    }
    // A domain pair of our own, from the pid: doblab runs on run_domain_, the baseline on +1.
    run_domain_ = plan_.domain.value_or(20 + static_cast<int>(::getpid() % 100) * 2);
    base_domain_ = run_domain_ + 1;
    scenario_ = load_scenario(config_);
    make_pki();
  }

  int run() {
    const auto t0 = std::chrono::steady_clock::now();
    result_["schema"] = "doblab-bench/1";
    result_["quick"] = plan_.quick;
    result_["repetitions"] = plan_.repetitions;
    result_["config"] = config_;
    result_["pid"] = static_cast<long>(::getpid());
    result_["temp_dir"] = tmp_.path.string();
    result_["domains"] = json{{"doblab", run_domain_}, {"baseline", base_domain_}};
    result_["plan"] = json{{"lockstep_duration_s", plan_.lockstep_duration},
                           {"lockstep_sample_time_s", scenario_.sample_time},
                           {"lockstep_samples", lockstep_samples()},
                           {"realtime_duration_1khz_s", plan_.realtime_duration_1khz},
                           {"realtime_duration_s", plan_.realtime_duration},
                           {"rates_hz", plan_.rates_hz}};
    result_["machine"] = machine();
    result_["started"] = now_iso();

    std::vector<json> be, rel, nomon, mon, nomon_rel, sec_base, sec_lock, dash;
    std::map<int, std::vector<json>> rt, per;
    for (int rep = 0; rep < plan_.repetitions && !g_interrupted; ++rep) {
      const bool reverse = rep % 2 == 1;
      progress("repetition " + std::to_string(rep + 1) + "/" + std::to_string(plan_.repetitions));
      // lockstep group: reliable baseline | doblab (reliable QoS) | doblab (configured QoS) |
      // best-effort baseline | doblab (configured QoS) with monitor
      std::vector<std::function<void()>> steps{
          [&] { rel.push_back(baseline_lockstep(true)); },
          [&] { nomon_rel.push_back(doblab_lockstep(false, true)); },
          [&] { nomon.push_back(doblab_lockstep(false)); },
          [&] { be.push_back(baseline_lockstep(false)); },
          [&] { mon.push_back(doblab_lockstep(true)); },
          [&] { dash.push_back(doblab_lockstep_dashboard()); }};
      if (!pki_.empty()) {  // secure pair, next to each other: secure ping-pong | secure doblab
        steps.push_back([&] { sec_base.push_back(baseline_lockstep(secure_reliable(), pki_)); });
        steps.push_back([&] { sec_lock.push_back(doblab_lockstep(false, false, pki_)); });
      }
      if (reverse) std::reverse(steps.begin(), steps.end());
      for (auto& s : steps) {
        if (!g_interrupted) s();
      }
      for (int hz : plan_.rates_hz) {
        std::vector<std::function<void()>> pair{[&] { per[hz].push_back(baseline_periodic(hz)); },
                                                [&] { rt[hz].push_back(doblab_realtime(hz)); }};
        if (reverse) std::reverse(pair.begin(), pair.end());
        for (auto& s : pair) {
          if (!g_interrupted) s();
        }
      }
    }
    if (g_interrupted) {
      std::cerr << "doblab bench: interrupted\n";
      return 130;
    }
    progress("simulate / analyze (in process)");
    result_["simulate"] = simulate_figures();
    result_["analyze"] = analyze_figures();
    progress("sweep throughput (sweep points, 1 thread vs all cores)");
    const bench::SweepThroughput sweep = bench::measure_sweep_throughput(config_, plan_.quick || plan_.tiny);
    result_["sweep"] = sweep.json;
    for (const auto& e : sweep.errors) error(e);

    // ---- medians and ratios
    json base;
    base["lockstep"]["reliable"] = lockstep_baseline_json(rel);
    base["lockstep"]["best_effort"] = lockstep_baseline_json(be);
    json lock;
    lock["lockstep_qos"] = to_string(scenario_.network.lockstep_qos);
    lock["no_monitor"] = lockstep_json(nomon);
    lock["no_monitor_reliable_qos"] = lockstep_json(nomon_rel);
    lock["monitor"] = lockstep_json(mon);
    json sec{{"pki", pki_.empty() ? json(nullptr) : json("scripts/make-pki.sh in the temp dir")},
             {"baseline_qos", secure_reliable() ? "reliable" : "best_effort"},
             {"lockstep", lockstep_json(sec_lock)},
             {"baseline", lockstep_baseline_json(sec_base)}};
    result_["security"] = sec;
    lock["monitor_dashboard_client"] = lockstep_json(dash);  // the monitor serving a connected page
    json rts = json::array();
    for (int hz : plan_.rates_hz) rts.push_back(realtime_json(hz, rt[hz], per[hz]));
    base["periodic"] = json::array();
    for (const auto& r : rts) base["periodic"].push_back(json{{"rate_hz", r["rate_hz"]}, {"figures", r["baseline"]}});
    result_["baseline"] = base;
    result_["lockstep"] = lock;
    result_["realtime"] = rts;

    const double r_nomon = median_at(nomon, "/steps_per_second");
    const double r_mon = median_at(mon, "/steps_per_second");
    const double r_nomon_rel = median_at(nomon_rel, "/steps_per_second");
    const double r_dash = median_at(dash, "/steps_per_second");
    const double r_rel = median_at(rel, "/exchanges_per_second");
    const double r_be = median_at(be, "/exchanges_per_second");
    json ratios{{"lockstep_vs_reliable", num_or_null(ratio(r_nomon, r_rel))},
                {"lockstep_vs_best_effort", num_or_null(ratio(r_nomon, r_be))},
                {"lockstep_reliable_qos_vs_reliable", num_or_null(ratio(r_nomon_rel, r_rel))},
                {"lockstep_with_monitor_vs_reliable", num_or_null(ratio(r_mon, r_rel))},
                {"secure_lockstep_vs_lockstep",
                 num_or_null(ratio(median_at(sec_lock, "/steps_per_second"), r_nomon))},
                {"secure_lockstep_vs_secure_pingpong",
                 num_or_null(ratio(median_at(sec_lock, "/steps_per_second"),
                                   median_at(sec_base, "/exchanges_per_second")))},
                {"monitor_cost", num_or_null(std::isfinite(ratio(r_mon, r_nomon)) ? 1.0 - ratio(r_mon, r_nomon)
                                                                                  : std::nan(""))},
                {"dashboard_vs_monitor", num_or_null(ratio(r_dash, r_mon))},
                {"dashboard_cost", num_or_null(std::isfinite(ratio(r_dash, r_mon)) ? 1.0 - ratio(r_dash, r_mon)
                                                                                   : std::nan(""))}};
    for (const auto& r : rts) {
      const std::string hz = std::to_string(r["rate_hz"].get<int>());
      ratios["realtime_" + hz + "hz_p99_vs_baseline"] = r["ratios"]["p99"];
      ratios["realtime_" + hz + "hz_miss_vs_baseline_overrun"] = r["ratios"]["miss_vs_overrun"];
    }
    result_["ratios"] = ratios;
    result_["targets"] = targets(ratios, rts);
    result_["targets"].push_back(json{{"name", "sweep scaling (all cores / 1 core)"}, {"value", sweep.json["scaling"]},
                                      {"target", ">= 0.8 x cores"}, {"met", sweep.json["met"]}});
    result_["errors"] = errors_;
    result_["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result_["machine"]["load_average_end"] = loadavg();
    return errors_.empty() ? 0 : 1;
  }

  const json& result() const { return result_; }

  std::string table() const;

 private:
  std::int64_t lockstep_samples() const {
    return static_cast<std::int64_t>(std::llround(plan_.lockstep_duration / scenario_.sample_time));
  }
  double rt_duration(int hz) const { return hz == 1000 ? plan_.realtime_duration_1khz : plan_.realtime_duration; }

  static void progress(const std::string& what) { std::cerr << "doblab bench: " << what << "\n"; }

  std::string fresh_dir(const std::string& tag) {
    const fs::path d = tmp_.path / (tag + "-" + std::to_string(++counter_));
    fs::create_directories(d);
    return d.string();
  }

  void error(const std::string& what) {
    std::cerr << "doblab bench: " << what << "\n";
    errors_.push_back(what);
  }

  // ---- baseline: a pong and a ping on the baseline domain
  json pingpong(const std::string& tag, const std::vector<std::string>& common, double ping_bound) {
    const std::string dir = fresh_dir(tag);
    std::vector<std::string> pong_args{"--role", "pong", "--domain", std::to_string(base_domain_), "--match-timeout",
                                       "15", "--timeout", std::to_string(ping_bound + 20)};
    std::vector<std::string> ping_args{"--role", "ping", "--domain", std::to_string(base_domain_), "--match-timeout",
                                       "15", "--timeout", std::to_string(ping_bound)};
    pong_args.insert(pong_args.end(), common.begin(), common.end());
    ping_args.insert(ping_args.end(), common.begin(), common.end());
    const Spawned pong = spawn_process(pingpong_, pong_args, dir + "/pong.out", dir + "/pong.err");
    Spawned ping;
    try {
      ping = spawn_process(pingpong_, ping_args, dir + "/ping.out", dir + "/ping.err");
    } catch (...) {
      ::kill(pong.pid, SIGTERM);
      wait_process(pong, 5.0);
      throw;
    }
    const Finished fping = wait_process(ping, ping_bound + 10);
    const Finished fpong = wait_process(pong, fping.ok() ? 10.0 : 2.0);
    json j;
    if (fping.ok()) {
      std::istringstream lines(read_text_file(dir + "/ping.out"));
      for (std::string line; std::getline(lines, line);) {
        const json parsed = json::parse(line, nullptr, false);
        if (!parsed.is_discarded() && parsed.is_object()) j = parsed;
      }
    }
    const std::string why = tail_of(dir + "/ping.err");
    fs::remove_all(dir);  // after reading; fresh_dir names are never reused
    if (!fping.ok() || j.is_null()) {
      error("baseline " + tag + ": doblab-pingpong ping " + fping.describe() + ": " + why);
      return json{{"error", fping.describe()}};
    }
    if (!fpong.ok()) error("baseline " + tag + ": doblab-pingpong pong " + fpong.describe());
    return j;
  }

  json baseline_lockstep(bool reliable, const std::string& pki = "") {
    const std::int64_t n = lockstep_samples();
    std::vector<std::string> common{"--mode", "lockstep", "--qos", reliable ? "reliable" : "best_effort",
                                    "--count", std::to_string(n), "--warmup", "0"};
    if (!pki.empty()) common.insert(common.end(), {"--pki", pki});
    // 2 ms per exchange is 20x the expected round trip; plus discovery.
    return pingpong(std::string(pki.empty() ? "" : "secure-") + (reliable ? "baseline-reliable" : "baseline-best-effort"),
                    common, 30.0 + 2e-3 * static_cast<double>(n));
  }

  // The secure baseline uses the loop QoS of the secure doblab run it is compared with.
  bool secure_reliable() const { return scenario_.network.lockstep_qos == LockstepQos::reliable; }

  // A PKI of our own (scripts/make-pki.sh, argv); without one the security case is skipped.
  void make_pki() {
    const std::string script = doblab::data_file("scripts/make-pki.sh");
    const std::string dir = (tmp_.path / "pki").string();
    const Spawned p = spawn_process("/bin/bash", {script, dir, "--nodes", "plant,controller,monitor,launcher"},
                                    (tmp_.path / "make-pki.log").string(), (tmp_.path / "make-pki.log").string());
    const Finished f = wait_process(p, 60);
    if (f.ok()) {
      pki_ = dir;
    } else {
      error("security: scripts/make-pki.sh " + f.describe() + ": " + tail_of((tmp_.path / "make-pki.log").string()));
    }
  }

  json baseline_periodic(int hz) {
    const double period = 1.0 / hz;
    const long n = std::lround(rt_duration(hz) * hz);
    char p[32];
    std::snprintf(p, sizeof p, "%.9g", period);
    const std::vector<std::string> common{"--mode", "periodic", "--qos", "best_effort", "--period", p,
                                          "--count", std::to_string(n), "--warmup", "0"};
    return pingpong("baseline-periodic-" + std::to_string(hz), common, 30.0 + rt_duration(hz) * 2);
  }

  // ---- doblab: the real launcher
  json doblab_run(const std::string& tag, std::vector<std::string> sets, bool monitor, double duration,
                  double run_bound, const std::vector<std::string>& extra = {},
                  const std::function<json(const std::string& launcher_log)>& while_running = {}) {
    const std::string dir = fresh_dir(tag);
    const std::string out = dir + "/run";
    std::vector<std::string> args{"run", config_, "--out", out, "--set",
                                  "network.domain=" + std::to_string(run_domain_)};
    char d[32];
    std::snprintf(d, sizeof d, "%.9g", duration);
    sets.push_back(std::string("duration=") + d);
    for (const auto& s : sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    if (!monitor) args.push_back("--no-monitor");
    args.push_back("--match-timeout");
    args.push_back("15");
    args.push_back("--timeout");
    args.push_back(std::to_string(run_bound));
    args.insert(args.end(), extra.begin(), extra.end());
    const Spawned p = spawn_process(doblab_, args, dir + "/launcher.log", dir + "/launcher.log");
    json beside;  // what `while_running` measured next to the run (the dashboard client)
    std::thread side;
    if (while_running) side = std::thread([&] { beside = while_running(dir + "/launcher.log"); });
    const Finished f = wait_process(p, run_bound + 15);
    if (side.joinable()) side.join();
    json j;
    if (f.ok()) {
      if (monitor) {
        j = json::parse(read_text_file(out + "/summary.json"), nullptr, false);
        if (j.is_discarded()) j = json();
      } else {
        // Without the monitor there is no summary.json: the plant's end record is in its log.
        std::istringstream lines(read_text_file(out + "/plant.log"));
        const std::string marker = "doblab-plant: done: ";
        for (std::string line; std::getline(lines, line);) {
          if (line.rfind(marker, 0) == 0) {
            const json parsed = json::parse(line.substr(marker.size()), nullptr, false);
            if (!parsed.is_discarded()) j = json{{"plant", parsed}, {"samples", parsed.value("samples", 0)}};
          }
        }
      }
    }
    const std::string why = tail_of(dir + "/launcher.log", 800);
    fs::remove_all(dir);
    if (!f.ok() || !j.is_object() || !j.contains("plant") || !j["plant"].is_object()) {
      error("doblab " + tag + ": doblab run " + f.describe() + (f.ok() ? " but wrote no result" : "") + ": " + why);
      return json{{"error", f.describe()}};
    }
    json r;
    r["wall_seconds"] = f.seconds;
    r["samples"] = j.value("samples", 0);
    r["diverged"] = j.value("diverged", false);
    r["steps_per_second"] = j["plant"].value("steps_per_second", 0.0);
    r["loop_seconds"] = j["plant"].value("loop_seconds", 0.0);
    r["plant"] = j["plant"];
    if (!beside.is_null()) r["beside"] = beside;
    if (j.contains("timing")) r["timing"] = j["timing"];
    if (j.contains("controller")) r["controller"] = j["controller"];
    if (r["diverged"].get<bool>()) error("doblab " + tag + ": the loop diverged (figures cover fewer samples)");
    return r;
  }

  // reliable_qos: network.lockstep_qos=reliable (like for like with the reliable baseline);
  // otherwise the scenario's own lockstep QoS.
  // pki: with DDS Security, that PKI.
  json doblab_lockstep(bool monitor, bool reliable_qos = false, const std::string& pki = "") {
    const double bound = 30.0 + 2e-3 * static_cast<double>(lockstep_samples());
    std::vector<std::string> sets{"mode=lockstep"};
    if (reliable_qos) sets.push_back("network.lockstep_qos=reliable");
    if (!pki.empty()) {
      sets.push_back("network.security.enabled=true");
      sets.push_back("network.security.pki_dir=" + pki);
    }
    return doblab_run(std::string(pki.empty() ? "" : "secure-") + (monitor ? "lockstep-monitor" : "lockstep") +
                          (reliable_qos ? "-reliable" : ""),
                      sets, monitor, plan_.lockstep_duration, bound);
  }

  // The monitor serves the live page (--dashboard 0) and one client reads the stream throughout.
  json doblab_lockstep_dashboard() {
    const double bound = 30.0 + 2e-3 * static_cast<double>(lockstep_samples());
    std::atomic<bool> never{false};
    json r = doblab_run("lockstep-dashboard", {"mode=lockstep"}, true, plan_.lockstep_duration, bound,
                        {"--dashboard", "0"}, [&](const std::string& log) {
                          return bench::watch_dashboard(log, bound + 10, never).json();
                        });
    if (r.contains("beside") && !r["beside"].value("connected", false)) {
      error("doblab lockstep-dashboard: the page client did not connect: " + r["beside"].value("error", ""));
    }
    return r;
  }

  json doblab_realtime(int hz) {
    char ts[32];
    std::snprintf(ts, sizeof ts, "%.9g", 1.0 / hz);
    json r = doblab_run("realtime-" + std::to_string(hz), {"mode=realtime", std::string("sample_time=") + ts}, true,
                        rt_duration(hz), 45.0 + 2 * rt_duration(hz));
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
                          {"overruns", r["plant"].value("overruns", 0)}};
    }
    return r;
  }

  // ---- JSON summaries (medians over repetitions)
  json lockstep_baseline_json(const std::vector<json>& reps) const {
    return json{{"exchanges_per_second", num_or_null(median_at(reps, "/exchanges_per_second"))},
                {"rtt_us", median_pct(reps, "/rtt_us")},
                {"resends", num_or_null(sum_at(reps, "/resends"))},
                {"repetitions", reps}};
  }

  json lockstep_json(const std::vector<json>& reps) const {
    std::vector<json> slim;
    for (const auto& r : reps) {
      json s = r;
      s.erase("controller");
      slim.push_back(s);
    }
    json j{{"steps_per_second", num_or_null(median_at(reps, "/steps_per_second"))},
           {"repetitions", slim}};
    if (!reps.empty() && reps.front().contains("timing")) j["latency_us"] = median_pct(reps, "/timing/command_latency_us");
    return j;
  }

  json realtime_json(int hz, const std::vector<json>& rt, const std::vector<json>& per) const {
    json d;
    d["latency_us"] = median_pct(rt, "/figures/latency_us");
    d["deadline_miss_pct"] = num_or_null(median_at(rt, "/figures/deadline_miss_pct"));
    d["deadline_misses_total"] = num_or_null(sum_at(rt, "/figures/deadline_misses"));
    d["samples_total"] = num_or_null(sum_at(rt, "/samples"));
    d["wake_latency_us"] = median_pct(rt, "/figures/wake_latency_us");
    d["controller_jitter_rms_us"] = num_or_null(median_at(rt, "/figures/controller_jitter_rms_us"));
    d["overruns_total"] = num_or_null(sum_at(rt, "/figures/overruns"));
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
                {"duration_s", rt_duration(hz)},
                {"doblab", d},
                {"baseline", b},
                {"ratios", ratios},
                {"repetitions", json{{"doblab", rt_slim}, {"baseline", per}}}};
  }

  json targets(const json& ratios, const json& rts) const {
    json t = json::array();
    auto add = [&](const std::string& name, const json& value, const std::string& target, std::optional<bool> met) {
      t.push_back(json{{"name", name}, {"value", value}, {"target", target},
                       {"met", met ? json(*met) : json(nullptr)}});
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
    add("monitor cost (1 - with/without)", ratios["monitor_cost"], "<= 0.10", le(ratios["monitor_cost"], 0.10));
    add("secure lockstep rate / secure ping-pong rate", ratios["secure_lockstep_vs_secure_pingpong"], ">= 0.9",
        ge(ratios["secure_lockstep_vs_secure_pingpong"], 0.9));
    add("dashboard cost (1 - with a page client/monitor alone)", ratios["dashboard_cost"], "<= 0.05",
        le(ratios["dashboard_cost"], 0.05));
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

  // ---- in process
  json simulate_figures() const {
    json out;
    for (const bool friction : {true, false}) {
      std::vector<std::string> o{"duration=1.0"};
      if (!friction) {
        o.push_back("plant.disturbance.friction.coulomb=0");
        o.push_back("plant.disturbance.friction.viscous=0");
      }
      const Scenario s = load_scenario(config_, o);
      std::vector<double> rates, secs;
      for (int i = 0; i < plan_.simulate_repetitions; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const SimulationResult r = simulate(s, false);
        const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        secs.push_back(dt);
        rates.push_back(static_cast<double>(s.samples()) / dt);
        (void)r;
      }
      out[friction ? "with_friction" : "without_friction"] =
          json{{"samples", s.samples()}, {"samples_per_second", median(rates)}, {"seconds", median(secs)},
               {"repetitions", plan_.simulate_repetitions}};
    }
    return out;
  }

  json analyze_figures() {
    std::vector<double> in_ms, sub_ms;
    const Scenario s = load_scenario(config_);
    for (int i = 0; i < std::max(3, plan_.repetitions); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const analysis::AnalysisResult r = analysis::analyze(s);
      in_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      (void)r;
    }
    bool sub_ok = true;
    for (int i = 0; i < 3 && sub_ok; ++i) {
      const Spawned p = spawn_process(doblab_, {"analyze", config_, "--json"}, "/dev/null", "/dev/null");
      const Finished f = wait_process(p, 120);
      sub_ok = f.ok();
      if (sub_ok) sub_ms.push_back(f.seconds * 1e3);
    }
    if (!sub_ok) error("doblab analyze --json as a subprocess failed");
    return json{{"in_process_ms", num_or_null(median(in_ms))},
                {"subprocess_ms", sub_ok ? num_or_null(median(sub_ms)) : json(nullptr)},
                {"note", "subprocess_ms = wall time of `doblab analyze CONFIG --json` (process start, YAML, JSON)"}};
  }

  // ---- machine facts
  static json loadavg() {
    std::ifstream in("/proc/loadavg");
    double a = 0, b = 0, c = 0;
    in >> a >> b >> c;
    return json::array({a, b, c});
  }

  static json machine() {
    json m;
    std::ifstream cpu("/proc/cpuinfo");
    std::string line, model = "unknown";
    while (std::getline(cpu, line)) {
      if (line.rfind("model name", 0) == 0) {
        const auto c = line.find(':');
        if (c != std::string::npos) model = line.substr(c + 2);
        break;
      }
    }
    m["cpu_model"] = model;
    m["cores"] = std::thread::hardware_concurrency();
    utsname u{};
    if (::uname(&u) == 0) {
      m["kernel"] = std::string(u.sysname) + " " + u.release + " " + u.machine;
      m["kernel_version"] = u.version;
    }
    m["load_average_start"] = loadavg();
    m["euid"] = ::geteuid();
    return m;
  }

  static std::string now_iso() {
    const std::time_t t = std::time(nullptr);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return buf;
  }

  Plan plan_;
  std::string config_;
  Scenario scenario_;
  std::string bins_, doblab_, pingpong_;
  std::string pki_;  // the security case's PKI ("" = none: skipped)
  int run_domain_ = 0, base_domain_ = 0;
  TempDir tmp_;
  int counter_ = 0;
  json result_;
  std::vector<std::string> errors_;
};

std::string fmt(const json& v, const char* f = "%.1f") {
  if (!v.is_number()) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v.get<double>());
  return buf;
}

std::string met(const json& targets, const std::string& name) {
  for (const auto& t : targets) {
    if (t["name"] == name) return t["met"].is_boolean() ? (t["met"].get<bool>() ? "yes" : "**no**") : "n/a";
  }
  return "";
}

// The Markdown report: the headline ratios, then the per-rate detail and the in-process figures.
std::string markdown_table(const json& j) {
  std::ostringstream o;
  const json& m = j["machine"];
  const json& rt = j["realtime"];
  const json& t = j["targets"];
  o << "doblab bench (" << (j["quick"].get<bool>() ? "--quick" : "full") << ", median of "
    << j["repetitions"].get<int>() << " repetitions, alternated with the baseline)\n"
    << "machine: " << m.value("cpu_model", "?") << ", " << m.value("cores", 0) << " cores, "
    << m.value("kernel", "?") << "; load " << m["load_average_start"].dump() << " -> "
    << m["load_average_end"].dump() << "\n";
  if (!rt.empty()) {
    const json& rep0 = rt[0]["repetitions"]["doblab"];
    if (!rep0.empty() && rep0[0].contains("plant") && rep0[0]["plant"].contains("scheduling")) {
      const json& s = rep0[0]["plant"]["scheduling"];
      o << "plant scheduling: " << s.value("policy", "?") << " priority " << s.value("priority", 0)
        << ", memory locked " << (s.value("memory_locked", false) ? "yes" : "no") << ", timer slack "
        << s.value("timer_slack_ns", -1L) << " ns\n";
    }
  }
  o << "\n| figure | doblab | bare Fast DDS baseline | ratio | target | met |\n"
    << "|---|---:|---:|---:|---|---|\n";
  const json& lk = j["lockstep"];
  const json& bl = j["baseline"]["lockstep"];
  o << "| lockstep rate (lockstep_qos=" << lk.value("lockstep_qos", "?")
    << "), samples/s vs reliable ping-pong exchanges/s | " << fmt(lk["no_monitor"]["steps_per_second"], "%.0f")
    << " | " << fmt(bl["reliable"]["exchanges_per_second"], "%.0f") << " | " << fmt(j["ratios"]["lockstep_vs_reliable"], "%.2f")
    << " | >= 0.8 | " << met(t, "lockstep rate / reliable baseline rate") << " |\n";
  o << "| lockstep rate with network.lockstep_qos=reliable vs reliable ping-pong | "
    << fmt(lk["no_monitor_reliable_qos"]["steps_per_second"], "%.0f") << " | "
    << fmt(bl["reliable"]["exchanges_per_second"], "%.0f") << " | "
    << fmt(j["ratios"]["lockstep_reliable_qos_vs_reliable"], "%.2f") << " | (like for like) | |\n";
  o << "| lockstep rate vs best-effort ping-pong | " << fmt(lk["no_monitor"]["steps_per_second"], "%.0f") << " | "
    << fmt(bl["best_effort"]["exchanges_per_second"], "%.0f") << " | " << fmt(j["ratios"]["lockstep_vs_best_effort"], "%.2f")
    << " | >= 0.9 (aim) | " << met(t, "lockstep rate / best-effort baseline rate (aim)") << " |\n";
  o << "| lockstep rate with monitor (cost = 1 - with/without) | " << fmt(lk["monitor"]["steps_per_second"], "%.0f")
    << " | without: " << fmt(lk["no_monitor"]["steps_per_second"], "%.0f") << " | cost "
    << fmt(j["ratios"]["monitor_cost"].is_number() ? json(100.0 * j["ratios"]["monitor_cost"].get<double>()) : json(nullptr),
           "%.1f %%")
    << " | <= 10 % | " << met(t, "monitor cost (1 - with/without)") << " |\n";
  if (j.contains("security")) {
    const json& sc = j["security"];
    o << "| secure lockstep rate (DDS Security) vs secure ping-pong (" << sc.value("baseline_qos", "?") << ") | "
      << fmt(sc["lockstep"]["steps_per_second"], "%.0f") << " | " << fmt(sc["baseline"]["exchanges_per_second"], "%.0f")
      << " | " << fmt(j["ratios"]["secure_lockstep_vs_secure_pingpong"], "%.2f") << " | >= 0.9 | "
      << met(t, "secure lockstep rate / secure ping-pong rate") << " |\n";
    o << "| secure lockstep rate vs unsecured lockstep rate | " << fmt(sc["lockstep"]["steps_per_second"], "%.0f")
      << " | unsecured: " << fmt(lk["no_monitor"]["steps_per_second"], "%.0f") << " | "
      << fmt(j["ratios"]["secure_lockstep_vs_lockstep"], "%.2f") << " | (the cost of security) | |\n";
  }
  o << "| lockstep rate, monitor serving a connected dashboard client (cost vs monitor alone) | "
    << fmt(lk["monitor_dashboard_client"]["steps_per_second"], "%.0f") << " | monitor alone: "
    << fmt(lk["monitor"]["steps_per_second"], "%.0f") << " | cost "
    << fmt(j["ratios"]["dashboard_cost"].is_number() ? json(100.0 * j["ratios"]["dashboard_cost"].get<double>())
                                                     : json(nullptr),
           "%.1f %%")
    << " | <= 5 % | " << met(t, "dashboard cost (1 - with a page client/monitor alone)") << " |\n";
  for (const auto& r : rt) {
    const int hz = r["rate_hz"].get<int>();
    const std::string k = std::to_string(hz / 1000) + " kHz";
    const bool tgt = hz == 1000 || hz == 10000;
    o << "| realtime " << k << " latency p99, us (baseline: RTT p99) | " << fmt(r["doblab"]["latency_us"]["p99"]) << " | "
      << fmt(r["baseline"]["rtt_us"]["p99"]) << " | " << fmt(r["ratios"]["p99"], "%.2f") << " | "
      << (tgt ? "<= 1.3" : "") << " | " << (tgt ? met(t, "realtime " + k + " p99 / baseline RTT p99") : "") << " |\n";
    std::string target, m2;
    if (hz == 1000) {
      target = "0 misses";
      m2 = met(t, "realtime 1 kHz deadline misses (all repetitions)");
    } else if (hz == 10000) {
      target = "<= 1.5";
      m2 = met(t, "realtime 10 kHz miss % / baseline overrun %");
    }
    o << "| realtime " << k << " deadline-miss % (baseline: overrun %) | " << fmt(r["doblab"]["deadline_miss_pct"], "%.3f")
      << " (" << fmt(r["doblab"]["deadline_misses_total"], "%.0f") << " of " << fmt(r["doblab"]["samples_total"], "%.0f")
      << ") | " << fmt(r["baseline"]["overrun_pct"], "%.3f") << " (" << fmt(r["baseline"]["overruns_total"], "%.0f")
      << " of " << fmt(r["baseline"]["periods_total"], "%.0f") << ") | " << fmt(r["ratios"]["miss_vs_overrun"], "%.2f")
      << " | " << target << " | " << m2 << " |\n";
  }
  o << "\nRealtime detail (us; doblab latency = state deadline stamp -> command at the plant; baseline RTT = "
       "deadline -> pong at the ping; wake = wake-up after the deadline):\n\n"
    << "| rate | doblab p50 | p90 | p99 | p99.9 | max | wake p99 | wake max | ctrl jitter rms | baseline p50 | p90 | p99 "
       "| p99.9 | max | wake p99 | wake max |\n"
    << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : rt) {
    const json& d = r["doblab"];
    const json& b = r["baseline"];
    o << "| " << r["rate_hz"].get<int>() / 1000 << " kHz";
    for (const auto& key : kPctKeys) o << " | " << fmt(d["latency_us"][key]);
    o << " | " << fmt(d["wake_latency_us"]["p99"]) << " | " << fmt(d["wake_latency_us"]["max"]) << " | "
      << fmt(d["controller_jitter_rms_us"]);
    for (const auto& key : kPctKeys) o << " | " << fmt(b["rtt_us"][key]);
    o << " | " << fmt(b["wake_latency_us"]["p99"]) << " | " << fmt(b["wake_latency_us"]["max"]) << " |\n";
  }
  o << "\nLockstep round trips (us): reliable baseline p50 " << fmt(bl["reliable"]["rtt_us"]["p50"]) << ", p99 "
    << fmt(bl["reliable"]["rtt_us"]["p99"]) << "; best-effort baseline p50 " << fmt(bl["best_effort"]["rtt_us"]["p50"])
    << ", p99 " << fmt(bl["best_effort"]["rtt_us"]["p99"]) << "; doblab lockstep state->command latency p50 "
    << fmt(lk["monitor"].contains("latency_us") ? lk["monitor"]["latency_us"]["p50"] : json(nullptr)) << ", p99 "
    << fmt(lk["monitor"].contains("latency_us") ? lk["monitor"]["latency_us"]["p99"] : json(nullptr)) << "\n";
  const json& sim = j["simulate"];
  o << "\n| in process | value |\n|---|---:|\n"
    << "| simulate with friction, samples/s | " << fmt(sim["with_friction"]["samples_per_second"], "%.0f") << " |\n"
    << "| simulate without friction, samples/s | " << fmt(sim["without_friction"]["samples_per_second"], "%.0f") << " |\n"
    << "| analyze (in process), ms | " << fmt(j["analyze"]["in_process_ms"], "%.2f") << " |\n"
    << "| `doblab analyze --json` (subprocess), ms | " << fmt(j["analyze"]["subprocess_ms"], "%.1f") << " |\n";
  for (const auto& r : j.value("sweep", json::object()).value("table", json::array())) {  // cli/bench_sweep.hpp
    const std::string target = r[2].get<std::string>();
    o << "| " << r[0].get<std::string>() << " | " << r[1].get<std::string>()
      << (target.empty() ? "" : " (target " + target + ": " + r[3].get<std::string>() + ")") << " |\n";
  }
  if (!j["errors"].empty()) {
    o << "\nErrors:\n";
    for (const auto& e : j["errors"]) o << "- " << e.get<std::string>() << "\n";
  }
  return o.str();
}

std::string Bench::table() const { return markdown_table(result_); }


int parse_int(const std::string& flag, const std::string& text) {
  const double v = parse_double(flag, text);
  if (v != std::floor(v) || v < 1 || v > 1000) throw UsageError(flag + ": expected an integer in [1, 1000], got '" + text + "'");
  return static_cast<int>(v);
}

}  // namespace

int cmd_bench(const Args& args) {
  Plan plan;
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
    } else if (a == "--quick") {
      plan.quick = true;
    } else if (a == "--tiny") {  // hidden: the CI smoke test (schema only, figures meaningless)
      plan.tiny = true;
      plan.quick = true;
    } else if (a == "--out") {
      out = value();
      if (out->empty()) throw UsageError("--out needs a file name");
    } else if (a == "--repetitions") {
      reps = parse_int(a, value());
    } else if (a == "--config") {
      config = value();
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
    Bench bench(plan, config);
    rc = bench.run();
    if (rc != 130) {
      std::cout << bench.table();
      if (out) {
        const fs::path p(*out);
        if (p.has_parent_path()) fs::create_directories(p.parent_path());
        std::ofstream f(*out);
        if (!f) throw std::runtime_error("cannot write " + *out);
        f << bench.result().dump(2) << "\n";
        std::cout << "\nwrote " << *out << "\n";
      }
    }
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  return rc;
}

}  // namespace doblab::cli
