#include "cli/bench/bench_sweep.hpp"

#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/study/sweep.hpp"
#include "core/scenario/config.hpp"

namespace doblab::bench {

namespace {

// CPU time of this process (every thread), s.
double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string fmt(const std::optional<double>& v, const char* f) {
  if (!v) return "n/a";
  char t[64];
  std::snprintf(t, sizeof t, f, *v);
  return t;
}

}  // namespace

SweepThroughput measure_sweep_throughput(const std::string& config, bool quick) {
  SweepThroughput r;
  r.cores = std::max(1u, std::thread::hardware_concurrency());
  r.points = static_cast<int>(r.cores) * (quick ? 4 : 12);
  r.target = 0.8 * r.cores;
  double alpha = 1.0;
  try {
    alpha = load_scenario(config).alpha();
  } catch (const std::exception& e) {
    r.errors.push_back(std::string("sweep: ") + e.what());
  }
  const double lo = 0.8 * alpha, hi = 1.2 * alpha;
  char grid[128];
  std::snprintf(grid, sizeof grid, "controller.alpha=%.17g:%.17g:%d", lo, hi, r.points);
  r.grid = grid;
  analysis::SweepSetup setup;  // observed by simulate() in this process
  setup.config = config;
  // The sweep's point phase on `jobs` threads (cli/sweep.cpp's parallel_for: each index once).
  double cpu[2] = {0.0, 0.0}, wall[2] = {0.0, 0.0};  // per run: 1 thread, all cores
  auto one = [&](unsigned jobs) -> std::optional<double> {
    std::atomic<std::size_t> next{0};
    std::atomic<int> failed{0};
    auto worker = [&] {
      for (std::size_t i = next++; i < static_cast<std::size_t>(r.points); i = next++) {
        const double a = r.points > 1 ? lo + (hi - lo) * static_cast<double>(i) / (r.points - 1) : lo;
        const analysis::SweepPoint p = analysis::evaluate_point(setup, {{"controller.alpha", a}});
        if (!p.error.empty() || !p.observed) ++failed;
      }
    };
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_seconds();
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < jobs; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu[jobs > 1 ? 1 : 0] = cpu_seconds() - c0;
    wall[jobs > 1 ? 1 : 0] = seconds;
    if (failed > 0) {
      r.errors.push_back("sweep throughput: " + std::to_string(failed.load()) + " points not observed");
      return std::nullopt;
    }
    return seconds > 0.0 ? r.points / seconds : std::optional<double>();
  };
  if (r.errors.empty()) {
    (void)analysis::evaluate_point(setup, {{"controller.alpha", lo}});  // warm-up, not counted
    r.one_core_pps = one(1);
    r.all_cores_pps = one(r.cores);
  }
  // CPU seconds per wall second: how many cores the run really got (a loaded machine gives fewer
  // than `jobs`), and points per CPU second (equal in both runs when nothing serialises).
  std::optional<double> busy_one, busy_all, cpu_ratio;
  if (wall[0] > 0.0 && wall[1] > 0.0) {
    busy_one = cpu[0] / wall[0];
    busy_all = cpu[1] / wall[1];
    if (cpu[1] > 0.0) cpu_ratio = cpu[0] / cpu[1];  // (points/CPU-s all) / (points/CPU-s one)
  }
  std::ifstream la("/proc/loadavg");
  double load = -1.0;
  la >> load;
  if (r.one_core_pps && r.all_cores_pps && *r.one_core_pps > 0.0) {
    r.scaling = *r.all_cores_pps / *r.one_core_pps;
    r.met = *r.scaling >= r.target;
  }
  char target[64];
  std::snprintf(target, sizeof target, ">= %.2g (0.8 x %u cores)", r.target, r.cores);
  const std::string met = r.met ? (*r.met ? "yes" : "**no**") : "n/a";
  r.rows = {{"sweep (simulate, " + std::to_string(r.points) + " points), points/s on 1 core", fmt(r.one_core_pps, "%.1f"),
             "", ""},
            {"sweep points/s on all " + std::to_string(r.cores) + " cores", fmt(r.all_cores_pps, "%.1f"), "", ""},
            {"sweep scaling (all cores / 1 core)", fmt(r.scaling, "%.2f"), target, met},
            {"sweep cores actually used (CPU s / wall s), 1 thread / all cores; load average", fmt(busy_one, "%.2f") + " / " +
                 fmt(busy_all, "%.2f") + "; " + fmt(load, "%.2f"), "", ""},
            {"sweep points per CPU second, all cores / 1 thread (1 = no serialisation)", fmt(cpu_ratio, "%.2f"), "", ""}};
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  r.json = {{"cores", r.cores},
            {"points", r.points},
            {"grid", r.grid},
            {"observe", "simulate"},
            {"one_core_points_per_second", opt(r.one_core_pps)},
            {"all_cores_points_per_second", opt(r.all_cores_pps)},
            {"scaling", opt(r.scaling)},
            {"target", r.target},
            {"met", r.met ? nlohmann::json(*r.met) : nlohmann::json(nullptr)},
            {"cpu_seconds", {cpu[0], cpu[1]}},
            {"wall_seconds", {wall[0], wall[1]}},
            {"cores_used", {opt(busy_one), opt(busy_all)}},
            {"points_per_cpu_second_ratio", opt(cpu_ratio)},
            {"load_average", load},
            {"errors", r.errors},
            {"table", r.rows}};
  return r;
}

}  // namespace doblab::bench
