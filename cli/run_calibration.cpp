#include "cli/run_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/runtime/miss_rate_watch.hpp"
#include "launch/process.hpp"

namespace doblab::cli {

using nlohmann::json;

namespace {

// The ping's last JSON line on stdout.
std::optional<json> result_line(const std::string& path) {
  std::optional<json> j;
  std::istringstream lines(read_text_file(path));
  for (std::string line; std::getline(lines, line);) {
    json parsed = json::parse(line, nullptr, false);
    if (parsed.is_object() && parsed.contains("overrun_pct") && parsed["overrun_pct"].is_number()) j = std::move(parsed);
  }
  return j;
}

std::vector<std::string> pingpong_args(const Scenario& s, const std::string& role) {
  const long periods = std::max(200L, std::lround(0.25 / s.sample_time));
  char period[32];
  std::snprintf(period, sizeof period, "%.9g", s.sample_time);
  std::vector<std::string> a{"--role", role, "--domain", std::to_string(s.network.domain), "--mode", "periodic",
                             "--qos", "best_effort", "--period", period, "--count", std::to_string(periods),
                             "--warmup", "20", "--match-timeout", "10", "--timeout", role == "ping" ? "20" : "25"};
  if (!s.realtime.try_fifo) a.push_back("--no-fifo");
  return a;
}

}  // namespace

std::optional<json> calibrate_host(const Scenario& s, std::string& why) {
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::temp_directory_path(ec) / ("doblab-calibration-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    why = "cannot make " + dir.string() + ": " + ec.message();
    return std::nullopt;
  }
  const std::string exe = sibling_executable("doblab-pingpong");
  const std::string out = (dir / "ping.out").string(), err = (dir / "ping.err").string(), pong_log = (dir / "pong.log").string();
  std::optional<json> j;
  try {
    const pid_t pong = spawn_process(exe, pingpong_args(s, "pong"), pong_log, pong_log);
    const pid_t ping = spawn_process(exe, pingpong_args(s, "ping"), out, err);
    const ChildExit fping = wait_child(ping, 25.0, 1.0);
    wait_child(pong, fping.ok() ? 5.0 : 0.5, 1.0);
    j = fping.ok() ? result_line(out) : std::nullopt;
    if (!j) why = "doblab-pingpong " + fping.describe() + ": " + tail_of_file(err, 300);
  } catch (const std::exception& e) {
    why = e.what();
  }
  std::filesystem::remove_all(dir, ec);
  return j;
}

std::string calibration_line(const Scenario& s, const json& c) {
  const double pct = c.value("overrun_pct", 0.0);
  const json& rtt = c.contains("rtt_us") && c["rtt_us"].is_object() ? c["rtt_us"] : json::object();
  char line[400];
  std::snprintf(line, sizeof line,
                "calibration: a bare Fast DDS exchange every T_s = %g s overran %.1f %% of %lld periods on this host "
                "(round trip p50 %.0f us, p99 %.0f us)",
                s.sample_time, pct, static_cast<long long>(c.value("periods", 0LL)), rtt.value("p50", 0.0),
                rtt.value("p99", 0.0));
  std::string out(line);
  if (pct > 100.0 * runtime::MissRateWatch::kThreshold) {
    out.append(": expect deadline misses of that order; ").append(runtime::slower_rate_suggestion(s, pct / 100.0));
  }
  return out;
}

std::string calibration_comparison(const json& c, double run_miss_pct) {
  const double bare = c.value("overrun_pct", 0.0);
  char line[200];
  if (bare > 0.0) {
    std::snprintf(line, sizeof line, "  deadline misses %.3f %% against %.3f %% of the bare middleware before the run (ratio %.2f)\n",
                  run_miss_pct, bare, run_miss_pct / bare);
  } else {
    std::snprintf(line, sizeof line, "  deadline misses %.3f %%; the bare middleware overran none of its periods before the run\n",
                  run_miss_pct);
  }
  return line;
}

}  // namespace doblab::cli
