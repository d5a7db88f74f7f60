// Sessions on the wire (docs/design.md §3): the plant announces its session on doblab/session (default
// partition); a controller or monitor finds it, checks that it runs the same resolved scenario
// (exit 2 naming the first differing key otherwise) and then joins the run's partition. The
// plant's progress k travels on doblab/progress in the session's partition (a few bytes,
// best-effort), so the Session sample with the scenario text is published only at the start and
// when its state changes (republishing it every 2 ms cost the realtime loop).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/scenario/session.hpp"
#include "core/scenario/scenario.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"

namespace doblab::transport {

// Wrong session (different scenario, second plant, ambiguous run): exit 2.
class SessionError : public TransportError {
 public:
  using TransportError::TransportError;
};

struct SessionIdentity {
  std::uint64_t run_id = 0;
  std::string canonical;
  std::string digest;
  static SessionIdentity of(const Scenario& s, std::uint64_t run_id);
  runtime::PeerTag tag(const std::string& role) const { return {role, run_id, digest}; }
  std::string partition() const { return runtime::partition_of(run_id); }
};

class SessionAnnouncer {
 public:
  SessionAnnouncer(Participant& p, const Scenario& s, const SessionIdentity& id);
  ~SessionAnnouncer() { stop_progress(); }
  // Publishes the progress k on doblab/progress; the Session itself again only when `state`
  // differs from the announced one (running -> finished).
  void progress(std::int64_t k, const char* state = "running");
  // The progress from a thread of its own (normal priority) every `period`: the loop only
  // stores k (set_k, an atomic store). The launcher times realtime faults and --kill from it.
  void start_progress(std::chrono::milliseconds period);
  void set_k(std::int64_t k) { k_.store(k, std::memory_order_relaxed); }
  void stop_progress();

 private:
  SessionWriter writer_;
  ProgressWriter progress_writer_;
  std::mutex m_;  // progress() runs on the progress thread and, at the end, on the plant's
  msg::Session msg_;
  msg::Progress progress_;
  std::atomic<std::int64_t> k_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The newest doblab/progress k of each session's plant, from a reader in every session's
// partition. Only a writer of a live participant tagged role=plant of that run (and, when read,
// of the session's digest) counts: a stranger's progress is never shown. Bounded: samples of
// runs without a live plant are dropped, and at most kMaxEntries (run, writer) pairs are kept.
class ProgressBook {
 public:
  static constexpr std::size_t kMaxEntries = 1024;
  void take(const Participant& p, ProgressReader& r);
  // s.k() raised to the newest progress of the session's plants.
  std::int64_t k_of(const Participant& p, const msg::Session& s) const;

 private:
  std::map<std::pair<std::uint64_t, GuidPrefix>, std::int64_t> newest_;
};

// The live sessions announced on the domain, read for up to `wait` (several plants: several).
// with_progress: each Session's k is the newest doblab/progress of its plant (ProgressBook),
// read in every session's partition; otherwise k is the announced one.
std::vector<msg::Session> read_sessions(Participant& p, std::chrono::milliseconds wait, bool with_progress = false);

// Waits (bounded) for the session `run_id` and checks it runs `ours`; throws SessionError.
msg::Session join_session(Participant& p, const SessionIdentity& ours, std::chrono::milliseconds timeout,
                          const char* program);

// Standalone controller/monitor without --run-id: the one live session on the domain (a
// temporary participant reads the announcements); throws SessionError if none or several.
// What this participant has seen on its domain, one line per other participant, for a match
// timeout: its name and role, whether it belongs to this session (run id) and scenario (digest),
// secure or not against us, and those our security plugin refused; empty lines none.
std::vector<std::string> describe_domain(const Participant& p, const SessionIdentity& ours);

std::uint64_t find_run_id(const Scenario& s, std::chrono::milliseconds timeout, const char* program);

}  // namespace doblab::transport
