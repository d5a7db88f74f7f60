#include "cli/bench_sweep.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "core/analysis/sweep.hpp"
#include "core/config.hpp"

namespace doblab::bench {

namespace {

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
  const analysis::SweepSetup setup{config, {}, true};
  // The sweep's point phase on `jobs` threads (cli/sweep.cpp's parallel_for: each index once).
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
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < jobs; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
            {"sweep scaling (all cores / 1 core)", fmt(r.scaling, "%.2f"), target, met}};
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
            {"errors", r.errors},
            {"table", r.rows}};
  return r;
}

}  // namespace doblab::bench
