#include "cli/bench/bench_baseline.hpp"

#include <signal.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cli/bench/bench_stats.hpp"

namespace doblab::bench {

using nlohmann::json;

namespace {

// A pong and a ping with the `common` arguments; the ping bounded by ping_bound s, the pong 20 s
// longer (it outlives the ping).
json pingpong(Context& ctx, const std::string& tag, const std::vector<std::string>& common, double ping_bound) {
  const std::string dir = ctx.fresh_dir(tag);
  const std::string domain = std::to_string(ctx.base_domain());
  std::vector<std::string> pong_args{"--role", "pong", "--domain", domain, "--match-timeout",
                                     "15", "--timeout", std::to_string(ping_bound + 20)};
  std::vector<std::string> ping_args{"--role", "ping", "--domain", domain, "--match-timeout",
                                     "15", "--timeout", std::to_string(ping_bound)};
  pong_args.insert(pong_args.end(), common.begin(), common.end());
  ping_args.insert(ping_args.end(), common.begin(), common.end());
  const pid_t pong = cli::spawn_process(ctx.pingpong(), pong_args, dir + "/pong.out", dir + "/pong.err");
  pid_t ping = -1;
  try {
    ping = cli::spawn_process(ctx.pingpong(), ping_args, dir + "/ping.out", dir + "/ping.err");
  } catch (...) {
    ::kill(pong, SIGTERM);
    Context::wait(pong, 5.0);
    throw;
  }
  const cli::ChildExit fping = Context::wait(ping, ping_bound + 10);
  const cli::ChildExit fpong = Context::wait(pong, fping.ok() ? 10.0 : 2.0);
  json j;
  if (fping.ok()) {
    std::istringstream lines(cli::read_text_file(dir + "/ping.out"));
    for (std::string line; std::getline(lines, line);) {
      const json parsed = json::parse(line, nullptr, false);
      if (!parsed.is_discarded() && parsed.is_object()) j = parsed;
    }
  }
  const std::string why = cli::tail_of_file(dir + "/ping.err", 600);
  std::filesystem::remove_all(dir);  // after reading; fresh_dir names are never reused
  if (!fping.ok() || j.is_null()) {
    ctx.error("baseline " + tag + ": doblab-pingpong ping " + fping.describe() + ": " + why);
    return json{{"error", fping.describe()}};
  }
  if (!fpong.ok()) ctx.error("baseline " + tag + ": doblab-pingpong pong " + fpong.describe());
  return j;
}

}  // namespace

json baseline_lockstep(Context& ctx, bool reliable, const std::string& pki, bool session, std::int64_t warmup) {
  const std::int64_t n = ctx.lockstep_samples();
  std::vector<std::string> common{"--mode", "lockstep", "--qos", reliable ? "reliable" : "best_effort",
                                  "--count", std::to_string(n), "--warmup", std::to_string(warmup)};
  if (!pki.empty()) common.insert(common.end(), {"--pki", pki});
  if (session) common.push_back("--session");
  // 2 ms per exchange is 20x the expected round trip; plus discovery.
  return pingpong(ctx,
                  std::string(pki.empty() ? "" : "secure-") + (session ? "session-" : "") +
                      (reliable ? "baseline-reliable" : "baseline-best-effort"),
                  common, 30.0 + 2e-3 * static_cast<double>(n + warmup));
}

json baseline_periodic(Context& ctx, int hz, bool session) {
  const double period = 1.0 / hz;
  const double duration = ctx.realtime_duration(hz);
  const long n = std::lround(duration * hz);
  char p[32];
  std::snprintf(p, sizeof p, "%.9g", period);
  std::vector<std::string> common{"--mode", "periodic", "--qos", "best_effort", "--period", p,
                                  "--count", std::to_string(n), "--warmup", "0"};
  if (session) common.push_back("--session");
  return pingpong(ctx, std::string(session ? "session-" : "") + "baseline-periodic-" + std::to_string(hz), common,
                  30.0 + duration * 2);
}

json baseline_keyed_lockstep(Context& ctx, bool reliable, int instances, std::int64_t count) {
  const std::vector<std::string> common{"--mode", "lockstep", "--qos", reliable ? "reliable" : "best_effort",
                                        "--count", std::to_string(count), "--warmup", "100",
                                        "--instances", std::to_string(instances)};
  return pingpong(ctx, "baseline-keyed-" + std::to_string(instances), common,
                  30.0 + 2e-3 * static_cast<double>(count + 100) * instances);
}

json baseline_keyed_periodic(Context& ctx, int hz, int instances, double duration) {
  char p[32];
  std::snprintf(p, sizeof p, "%.9g", 1.0 / hz);
  const std::vector<std::string> common{"--mode", "periodic", "--qos", "best_effort", "--period", p,
                                        "--count", std::to_string(std::lround(duration * hz)), "--warmup", "0",
                                        "--instances", std::to_string(instances)};
  return pingpong(ctx, "baseline-keyed-periodic-" + std::to_string(instances), common, 30.0 + duration * 2);
}

bool secure_baseline_reliable(const Scenario& s) { return s.network.lockstep_qos == LockstepQos::reliable; }

json lockstep_baseline_json(const std::vector<json>& reps) {
  return json{{"exchanges_per_second", num_or_null(median_at(reps, "/exchanges_per_second"))},
              {"rtt_us", median_pct(reps, "/rtt_us")},
              {"resends", num_or_null(sum_at(reps, "/resends"))},
              {"repetitions", reps}};
}

}  // namespace doblab::bench
