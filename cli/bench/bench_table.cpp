#include "cli/bench/bench_table.hpp"

#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli/bench/bench_stats.hpp"

namespace doblab::bench {

using nlohmann::json;

namespace {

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

// Was `group` measured (--only)? A result without "groups" measured all.
bool measured(const json& j, const std::string& group) {
  if (!j.contains("groups")) return true;
  for (const auto& g : j["groups"]) {
    if (g == group) return true;
  }
  return false;
}

std::string pct(const json& fraction) {
  return fmt(fraction.is_number() ? json(100.0 * fraction.get<double>()) : json(nullptr), "%.1f %%");
}

// One node's threads over its loop (doblab run --profile), the busiest first, idle ones left out.
void thread_rows(std::ostringstream& o, const std::string& node, const json& p) {
  int shown = 0;
  for (const auto& r : p["threads"]) {
    const double active = r["on_cpu_pct"].get<double>() + r["runnable_pct"].get<double>();
    if (active < 0.5 && !r["loop"].get<bool>()) continue;
    o << "| " << node << " | " << r["name"].get<std::string>() << (r["loop"].get<bool>() ? " (loop)" : "") << " | "
      << fmt(r["on_cpu_pct"]) << " | " << fmt(r["user_pct"]) << " | " << fmt(r["kernel_pct"]) << " | "
      << fmt(r["runnable_pct"]) << " | " << fmt(r["asleep_pct"]) << " | " << fmt(r["voluntary"], "%.0f") << " | "
      << fmt(r["involuntary"], "%.0f") << " |\n";
    if (++shown == 8) break;
  }
}

// --profile: per measured run (its last repetition), where each node's threads spent the loop.
void profile_tables(std::ostringstream& o, const json& j) {
  std::vector<std::pair<std::string, json>> runs;
  const json& lk = j.value("lockstep", json::object());
  if (lk.contains("monitor") && !lk["monitor"]["repetitions"].empty()) runs.emplace_back("lockstep", lk["monitor"]["repetitions"].back());
  for (const auto& r : j.value("realtime", json::array())) {
    const json& reps = r["repetitions"]["doblab"];
    if (!reps.empty()) runs.emplace_back("realtime " + std::to_string(r["rate_hz"].get<int>() / 1000) + " kHz", reps.back());
  }
  bool header = false;
  for (const auto& [what, rep] : runs) {
    if (!rep.contains("profile")) continue;
    if (!header) {
      o << "\nWhere the threads spent the loop (--profile; the last repetition; % of the loop's wall time: on CPU = "
           "user + kernel, runnable = waiting for a CPU, asleep = blocked; switches over the loop; threads below 0.5 % "
           "on CPU or runnable left out):\n";
      header = true;
    }
    o << "\n" << what << ":\n\n| node | thread | on CPU % | user % | kernel % | runnable % | asleep % | voluntary | "
         "involuntary |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const char* node : {"plant", "controller", "monitor"}) {
      if (rep["profile"].contains(node)) thread_rows(o, node, rep["profile"][node]);
    }
  }
}

}  // namespace

// The Markdown report: the headline ratios, then the per-rate detail and the in-process figures.
std::string markdown_table(const json& j) {
  std::ostringstream o;
  const json& m = j["machine"];
  const json& rt = j["realtime"];
  const json& t = j["targets"];
  o << "doblab bench (" << (j["quick"].get<bool>() ? "--quick" : "full") << ", median of "
    << j["repetitions"].get<int>() << " repetitions, alternated with the baseline)\n"
    << "machine: " << m.value("cpu_model", "?") << ", " << m.value("cores", 0) << " cores, " << m.value("kernel", "?")
    << "; load " << m["load_average_start"].dump() << " -> " << m["load_average_end"].dump() << "\n";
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
  if (measured(j, "lockstep")) {
    o << "| lockstep rate (lockstep_qos=" << lk.value("lockstep_qos", "?")
      << "), samples/s vs reliable ping-pong exchanges/s | " << fmt(lk["no_monitor"]["steps_per_second"], "%.0f")
      << " | " << fmt(bl["reliable"]["exchanges_per_second"], "%.0f") << " | "
      << fmt(j["ratios"]["lockstep_vs_reliable"], "%.2f") << " | >= 0.8 | "
      << met(t, "lockstep rate / reliable baseline rate") << " |\n";
    o << "| lockstep rate with network.lockstep_qos=reliable vs reliable ping-pong | "
      << fmt(lk["no_monitor_reliable_qos"]["steps_per_second"], "%.0f") << " | "
      << fmt(bl["reliable"]["exchanges_per_second"], "%.0f") << " | "
      << fmt(j["ratios"]["lockstep_reliable_qos_vs_reliable"], "%.2f") << " | (like for like) | |\n";
    o << "| lockstep rate vs best-effort ping-pong | " << fmt(lk["no_monitor"]["steps_per_second"], "%.0f") << " | "
      << fmt(bl["best_effort"]["exchanges_per_second"], "%.0f") << " | "
      << fmt(j["ratios"]["lockstep_vs_best_effort"], "%.2f") << " | >= 0.9 (aim) | "
      << met(t, "lockstep rate / best-effort baseline rate (aim)") << " |\n";
    o << "| lockstep rate with monitor (cost = 1 - with/without) | " << fmt(lk["monitor"]["steps_per_second"], "%.0f")
      << " | without: " << fmt(lk["no_monitor"]["steps_per_second"], "%.0f") << " | cost "
      << pct(j["ratios"]["monitor_cost"])
      << " | <= 5 % | " << met(t, "monitor cost (1 - with/without)") << " |\n";
  }
  if (j.contains("security") && measured(j, "security")) {
    const json& sc = j["security"];
    o << "| secure lockstep rate (DDS Security) vs secure ping-pong (" << sc.value("baseline_qos", "?") << ") | "
      << fmt(sc["lockstep"]["steps_per_second"], "%.0f") << " | " << fmt(sc["baseline"]["exchanges_per_second"], "%.0f")
      << " | " << fmt(j["ratios"]["secure_lockstep_vs_secure_pingpong"], "%.2f") << " | >= 0.9 | "
      << met(t, "secure lockstep rate / secure ping-pong rate") << " |\n";
    o << "| secure lockstep rate vs unsecured lockstep rate | " << fmt(sc["lockstep"]["steps_per_second"], "%.0f")
      << " | unsecured: " << fmt(lk["no_monitor"]["steps_per_second"], "%.0f") << " | "
      << fmt(j["ratios"]["secure_lockstep_vs_lockstep"], "%.2f") << " | (the cost of security) | |\n";
  }
  if (measured(j, "lockstep")) {
    o << "| lockstep rate, monitor serving a connected dashboard client (cost vs monitor alone) | "
      << fmt(lk["monitor_dashboard_client"]["steps_per_second"], "%.0f")
      << " | monitor alone: " << fmt(lk["monitor"]["steps_per_second"], "%.0f") << " | cost "
      << pct(j["ratios"]["dashboard_cost"])
      << " | <= 5 % | " << met(t, "dashboard cost (1 - with a page client/monitor alone)") << " |\n";
    const json& fox = lk.value("monitor_foxglove_client", json::object());
    o << "| lockstep rate, monitor feeding a subscribed Foxglove WebSocket client (cost vs monitor alone) | "
      << fmt(fox.value("steps_per_second", json(nullptr)), "%.0f") << " | monitor alone: "
      << fmt(lk["monitor"]["steps_per_second"], "%.0f") << " | cost " << pct(j["ratios"]["foxglove_cost"])
      << " | <= 2 % | " << met(t, "Foxglove client cost (1 - with a Foxglove client/monitor alone)") << " |\n";
  }
  if (j.contains("sessions") && measured(j, "sessions")) {
    const json& ss = j["sessions"];
    o << "| sessions and partitions cost: lockstep ping-pong (" << ss.value("qos", "?")
      << ") with doblab's sessions vs bare, exchanges/s (cost = 1 - with/without) | "
      << fmt(ss["lockstep_sessions"]["exchanges_per_second"], "%.0f")
      << " | bare: " << fmt(ss["lockstep_bare"]["exchanges_per_second"], "%.0f") << " | cost "
      << pct(j["ratios"]["sessions_cost"]) << " | <= 2 % | "
      << met(t, "sessions cost (1 - ping-pong with sessions/bare)") << " |\n";
    o << "| sessions at " << ss.value("periodic_rate_hz", 0) / 1000
      << " kHz: periodic ping-pong overrun % with sessions vs bare | "
      << fmt(ss["periodic_sessions"]["overrun_pct"], "%.3f")
      << " | bare: " << fmt(ss["periodic_bare"]["overrun_pct"], "%.3f") << " | "
      << fmt(j["ratios"]["sessions_periodic_overrun_vs_bare"], "%.2f") << " | | |\n";
    o << "| sessions: lockstep ping-pong round trip p50 with sessions vs bare, us | "
      << fmt(ss["lockstep_sessions"]["rtt_us"]["p50"]) << " | bare: " << fmt(ss["lockstep_bare"]["rtt_us"]["p50"])
      << " | " << fmt(j["ratios"]["sessions_rtt_p50_vs_bare"], "%.2f") << " | | |\n";
  }
  for (const auto& r : rt) {
    const int hz = r["rate_hz"].get<int>();
    const std::string k = std::to_string(hz / 1000) + " kHz";
    const bool tgt = hz == 1000 || hz == 10000;
    o << "| realtime " << k << " latency p99, us (baseline: RTT p99) | " << fmt(r["doblab"]["latency_us"]["p99"])
      << " | " << fmt(r["baseline"]["rtt_us"]["p99"]) << " | " << fmt(r["ratios"]["p99"], "%.2f") << " | "
      << (tgt ? "<= 1.3" : "") << " | " << (tgt ? met(t, "realtime " + k + " p99 / baseline RTT p99") : "") << " |\n";
    std::string target, m2;
    if (hz == 1000) {
      target = "0 misses";
      m2 = met(t, "realtime 1 kHz deadline misses (all repetitions)");
    } else if (hz == 10000) {
      target = "<= 1.5";
      m2 = met(t, "realtime 10 kHz miss % / baseline overrun %");
    }
    o << "| realtime " << k << " deadline-miss % (baseline: overrun %) | "
      << fmt(r["doblab"]["deadline_miss_pct"], "%.3f") << " (" << fmt(r["doblab"]["deadline_misses_total"], "%.0f")
      << " of " << fmt(r["doblab"]["samples_total"], "%.0f") << ") | " << fmt(r["baseline"]["overrun_pct"], "%.3f")
      << " (" << fmt(r["baseline"]["overruns_total"], "%.0f") << " of " << fmt(r["baseline"]["periods_total"], "%.0f")
      << ") | " << fmt(r["ratios"]["miss_vs_overrun"], "%.2f") << " | " << target << " | " << m2 << " |\n";
  }
  if (!rt.empty()) {
    o << "\nRealtime detail (us; doblab latency = state deadline stamp -> command at the plant; baseline RTT = "
         "deadline -> pong at the ping; wake = wake-up after the deadline; ctrl arrival p99 = "
         "p99 of |state arrival interval - T_s| at the controller; preempted = involuntary context switches of the node's loop "
         "thread over the run (the plant's loop, the controller's state listener), median):\n\n"
      << "| rate | doblab p50 | p90 | p99 | p99.9 | max | wake p99 | wake max | ctrl jitter rms | ctrl arrival p99 | "
         "plant preempted | ctrl preempted | baseline p50 | p90 | p99 | p99.9 | max | wake p99 | wake max |\n"
      << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& r : rt) {
      const json& d = r["doblab"];
      const json& b = r["baseline"];
      o << "| " << r["rate_hz"].get<int>() / 1000 << " kHz";
      for (const auto& key : kPctKeys) o << " | " << fmt(d["latency_us"][key]);
      o << " | " << fmt(d["wake_latency_us"]["p99"]) << " | " << fmt(d["wake_latency_us"]["max"]) << " | "
        << fmt(d["controller_jitter_rms_us"]) << " | "
        << fmt(d.value("controller_period_error_us", json::object()).value("p99", json(nullptr))) << " | "
        << fmt(d["loop_involuntary_switches"], "%.0f") << " | "
        << fmt(d.value("controller_loop_involuntary_switches", json(nullptr)), "%.0f");
      for (const auto& key : kPctKeys) o << " | " << fmt(b["rtt_us"][key]);
      o << " | " << fmt(b["wake_latency_us"]["p99"]) << " | " << fmt(b["wake_latency_us"]["max"]) << " |\n";
    }
  }
  if (measured(j, "lockstep")) {
    o << "\nLockstep round trips (us): reliable baseline p50 " << fmt(bl["reliable"]["rtt_us"]["p50"]) << ", p99 "
      << fmt(bl["reliable"]["rtt_us"]["p99"]) << "; best-effort baseline p50 "
      << fmt(bl["best_effort"]["rtt_us"]["p50"]) << ", p99 " << fmt(bl["best_effort"]["rtt_us"]["p99"])
      << "; doblab lockstep state->command latency p50 "
      << fmt(lk["monitor"].contains("latency_us") ? lk["monitor"]["latency_us"]["p50"] : json(nullptr)) << ", p99 "
      << fmt(lk["monitor"].contains("latency_us") ? lk["monitor"]["latency_us"]["p99"] : json(nullptr)) << "\n";
  }
  if (measured(j, "inprocess")) {
    const json& sim = j["simulate"];
    o << "\n| in process | value |\n|---|---:|\n"
      << "| simulate with friction, samples/s | " << fmt(sim["with_friction"]["samples_per_second"], "%.0f") << " |\n"
      << "| simulate without friction, samples/s | " << fmt(sim["without_friction"]["samples_per_second"], "%.0f")
      << " |\n"
      << "| simulate of the two-link arm, joint-samples/s (target >= 500000) | "
      << fmt(j.value("simulate_arm", json::object()).value("joint_samples_per_second", json(nullptr)), "%.0f") << " |\n"
      << "| `doblab export --mcap`, samples/s on one core (target >= 1000000) | "
      << fmt(j.value("mcap_export", json::object()).value("samples_per_second", json(nullptr)), "%.0f") << " |\n"
      << "| analyze (in process), ms | " << fmt(j["analyze"]["in_process_ms"], "%.2f") << " |\n"
      << "| `doblab analyze --json` (subprocess), ms | " << fmt(j["analyze"]["subprocess_ms"], "%.1f") << " |\n";
    for (const auto& r : j.value("sweep", json::object()).value("table", json::array())) {  // cli/bench/bench_sweep.hpp
      const std::string target = r[2].get<std::string>();
      o << "| " << r[0].get<std::string>() << " | " << r[1].get<std::string>()
        << (target.empty() ? "" : " (target " + target + ": " + r[3].get<std::string>() + ")") << " |\n";
    }
  }
  if (j.contains("axes")) {  // cli/bench/bench_axes.hpp
    o << "\n| axes | lockstep samples/s | keyed ping-pong exchanges/s | ratio (target >= 0.8) | 1 kHz joint miss % | "
         "keyed ping-pong instance miss % | ratio |\n|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& r : j["axes"]["table"]) {
      const json& l = r["lockstep"];
      const json& rt = r["realtime_1khz"];
      o << "| " << r["axes"].get<int>() << " | " << fmt(l["doblab_samples_per_second"], "%.0f") << " | "
        << fmt(l["keyed_pingpong_exchanges_per_second"], "%.0f") << " | " << fmt(l["ratio"], "%.2f") << " | "
        << fmt(rt["doblab_joint_miss_pct"], "%.2f") << " | " << fmt(rt["keyed_pingpong_instance_miss_pct"], "%.2f")
        << " | " << fmt(rt["ratio"], "%.2f") << " |\n";
    }
  }
  profile_tables(o, j);
  if (!j["errors"].empty()) {
    o << "\nErrors:\n";
    for (const auto& e : j["errors"]) o << "- " << e.get<std::string>() << "\n";
  }
  return o.str();
}

}  // namespace doblab::bench
