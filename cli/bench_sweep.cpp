#include "cli/bench_sweep.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "cli/process.hpp"
#include "core/config.hpp"

namespace doblab::bench {

namespace {

// Waits for `pid` at most `seconds`; kills it (by its pid) when it overruns. Exit code or −1.
int wait_bounded(pid_t pid, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (r < 0) return -1;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string fmt(const std::optional<double>& v, const char* f) {
  if (!v) return "n/a";
  char t[64];
  std::snprintf(t, sizeof t, f, *v);
  return t;
}

}  // namespace

SweepThroughput measure_sweep_throughput(const std::string& doblab, const std::string& config,
                                         const std::string& work_dir, bool quick) {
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
  char grid[128];
  std::snprintf(grid, sizeof grid, "controller.alpha=%.17g:%.17g:%d", 0.8 * alpha, 1.2 * alpha, r.points);
  r.grid = grid;
  auto one = [&](unsigned jobs) -> std::optional<double> {
    const std::string dir = work_dir + "/sweep-jobs" + std::to_string(jobs);
    const std::string log = dir + ".log";
    const pid_t pid = cli::spawn_process(
        doblab, {"sweep", config, "--grid", r.grid, "--observe", "simulate", "--jobs", std::to_string(jobs), "--out", dir},
        log, log);
    const int code = wait_bounded(pid, quick ? 60.0 : 600.0);
    if (code != 0) {
      r.errors.push_back("doblab sweep --jobs " + std::to_string(jobs) + " failed (exit " + std::to_string(code) +
                         "): " + cli::tail_of_file(log, 300));
      return std::nullopt;
    }
    try {
      std::ifstream in(dir + "/sweep.json");
      const nlohmann::json j = nlohmann::json::parse(in);
      return j.at("points_per_second").get<double>();
    } catch (const std::exception& e) {
      r.errors.push_back("doblab sweep --jobs " + std::to_string(jobs) + ": sweep.json unreadable: " + e.what());
      return std::nullopt;
    }
  };
  if (r.errors.empty()) {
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
