// The main() shared by the three nodes: options, scenario, stop signals, and one clear message
// and a non-zero exit for anything that escapes the node.
#pragma once

#include <sched.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <exception>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/runtime/clock.hpp"
#include "core/runtime/readiness.hpp"
#include "core/runtime/thread_profile.hpp"
#include "nodes/node_options.hpp"
#include "session/session_link.hpp"

namespace doblab::transport {

// Realtime mode: SCHED_FIFO + mlockall when permitted (else a warning), as JSON for the end
// event; null in lockstep and, with realtime.fifo_threads: loop, until the loop thread asks
// (loop_scheduling). Call before creating the participant so that with `all` its threads
// inherit it.
// The policy on the calling thread (and what its later threads inherit), as the end event's JSON.
inline nlohmann::json apply_scheduling(const Scenario& s, const char* program, const char* threads) {
  const SchedulingResult r = setup_realtime_scheduling(s.realtime.try_fifo, s.realtime.fifo_priority);
  if (!r.warning.empty()) std::cerr << program << ": warning: " << r.warning << "\n";
  return nlohmann::json{{"policy", r.policy}, {"priority", r.priority}, {"memory_locked", r.memory_locked},
                        {"timer_slack_ns", r.timer_slack_ns}, {"threads", threads}};
}

inline nlohmann::json realtime_scheduling_json(const Scenario& s, const char* program) {
  if (s.mode != TimingMode::realtime || s.realtime.fifo_threads != FifoThreads::all) return nullptr;
  return apply_scheduling(s, program, "all");
}

// The node's threads over its loop (core/runtime/thread_profile.hpp): a snapshot when the loop
// starts and one when it ends. The end record gets the loop thread's context switches in realtime
// (an involuntary one is the loop preempted by another runnable thread) and, with --profile, every
// thread's share of the loop's wall time. The loop thread is the one that called start(), unless
// loop_thread() names another (the controller's: the DDS thread that runs its state listener).
class LoopProfile {
 public:
  void start() {
    loop_tid_ = runtime::current_tid();
    before_ = runtime::snapshot_threads();
  }
  void loop_thread() {  // called on the loop's thread, first call wins
    if (!named_.exchange(true)) loop_tid_ = runtime::current_tid();
  }
  void stop() { profile_ = runtime::thread_profile(before_, runtime::snapshot_threads(), loop_tid_); }
  void add_to(nlohmann::json& detail, bool realtime, bool full) const {
    if (profile_.is_null()) return;
    const nlohmann::json& p = profile_;
    if (realtime) {
      for (const auto& r : p["threads"]) {
        if (r["loop"].get<bool>()) detail["loop_context_switches"] = {{"involuntary", r["involuntary"]}, {"voluntary", r["voluntary"]}};
      }
    }
    if (full) detail["profile"] = p;
  }

 private:
  runtime::ThreadSnapshot before_;
  nlohmann::json profile_;  // from stop(): one computation for every joint's end record
  std::atomic<int> loop_tid_{0};
  std::atomic<bool> named_{false};
};

// realtime.cpu: pin the calling thread (the plant's loop) to that CPU; the JSON says what happened.
inline void pin_loop_thread(const Scenario& s, const char* program, nlohmann::json& out) {
  if (s.mode != TimingMode::realtime || s.realtime.cpu < 0) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(s.realtime.cpu, &set);
  const bool ok = sched_setaffinity(0, sizeof set, &set) == 0;
  if (!ok) std::cerr << program << ": warning: realtime.cpu " << s.realtime.cpu << ": " << std::strerror(errno) << "\n";
  if (out.is_object()) out["loop_cpu"] = ok ? nlohmann::json(s.realtime.cpu) : nlohmann::json(nullptr);
}

// realtime.fifo_threads: loop — the calling thread (the loop's) alone gets the policy, once per
// thread; `out` gets the JSON the first time. Nothing in lockstep or with `all`.
inline void loop_scheduling(const Scenario& s, const char* program, nlohmann::json& out) {
  thread_local bool done = false;
  if (done || s.mode != TimingMode::realtime || s.realtime.fifo_threads != FifoThreads::loop) return;
  done = true;
  nlohmann::json applied = apply_scheduling(s, program, "loop");
  static std::mutex m;  // a listener thread and the main thread may both be first
  const std::lock_guard<std::mutex> lock(m);
  if (out.is_null()) out = std::move(applied);
}

// The session a controller or monitor joins: --run-id, else the one announced on the domain for
// this scenario (bounded by --match-timeout).
inline std::uint64_t session_run_id(const NodeOptions& o, const Scenario& s, const char* program) {
  if (o.run_id) return *o.run_id;
  return find_run_id(s, std::chrono::milliseconds(static_cast<long>(o.match_timeout * 1000)), program);
}

// A live member of `role` has joined the session and a reader of it is matched with `writer`
// (the session's node, not just any reader).
template <class W>
bool session_subscribed(const Participant& p, const SessionIdentity& id, const char* role, const W& writer) {
  std::vector<GuidPrefix> members;
  p.peers().members(role, id.run_id, id.digest, members);
  return !members.empty() && writer.matched_with(members);
}

// The readiness rule (core/runtime/readiness.hpp) bounded by --match-timeout, all at once (the
// plant) or in order (a joining peer): on failure "<program>: <what is missing> within T s
// (domain D, session S, secure|unsecured)", then what the participant saw on the domain
// (describe_domain: one "seen:" line per other participant, or that it saw nobody), and false.
enum class Readiness { all_at_once, in_order };
inline bool await_ready(Readiness rule, const std::vector<runtime::ReadinessCondition>& conditions,
                        const NodeOptions& o, const Scenario& s, const char* program, const Participant& dds,
                        const SessionIdentity& id, const std::function<void()>& refresh = {}) {
  MonotonicClock clock;
  const auto timeout = static_cast<std::int64_t>(o.match_timeout * 1e9);
  const auto unmet = rule == Readiness::all_at_once ? runtime::await_readiness(conditions, timeout, clock, refresh)
                                                    : runtime::await_readiness_in_order(conditions, timeout, clock);
  if (!unmet) return true;
  std::cerr << program << ": " << *unmet << " within " << o.match_timeout << " s (domain " << s.network.domain
            << ", session " << runtime::run_id_text(id.run_id) << (dds.security() ? ", secure" : ", unsecured") << ")\n";
  const std::vector<std::string> seen = describe_domain(dds, id);
  if (seen.empty()) {
    std::cerr << "  nobody else was seen on domain " << s.network.domain
              << " (no peer reached this one: the peers' DDS profile, network.profile, or a firewall)\n";
  }
  for (const std::string& line : seen) std::cerr << "  seen: " << line << "\n";
  return false;
}

template <class Node>
int node_main(int argc, char** argv, const char* program, const char* description) {
  const NodeOptions o = parse_node_options(argc, argv, program, description);
  const Scenario s = load_node_scenario(o);
  auto on_signal = [](int) { g_stop_requested = true; };
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // Launched by `doblab run`: a launcher killed with SIGKILL still stops its nodes (SIGTERM →
  // clean stop); if it is already gone, stop now.
  if (o.parent_pid) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != static_cast<pid_t>(*o.parent_pid)) {
      std::cerr << program << ": the launcher (pid " << *o.parent_pid << ") is gone\n";
      return 1;
    }
  }
  try {
    Node node(o, s);
    const int rc = node.run();
    return rc == 3 && stop_requested() ? 130 : rc;  // a wait for the peers ended by the signal
  } catch (const ProfileError& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 2;
  } catch (const SessionError& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 2;
  } catch (const NoPeerError& e) {
    std::cerr << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace doblab::transport
