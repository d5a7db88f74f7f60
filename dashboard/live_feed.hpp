// LiveFeed: the thread-safe, decimating live stream behind the dashboard (docs/design.md §9).
//
// Producer side (the monitor's receive loop): push() copies one joined sample — the row that
// MonitorEngine's SampleJoin (core/runtime/monitor_engine.hpp) released for the record, so the
// page and trajectory.csv come from one join — and push_event() one event into bounded
// lock-free rings (BoundedQueue) and return at once; a full ring counts the record as `overflow`
// and drops it. Nothing on the producer path locks, waits or allocates (events carry strings:
// they are rare).
//
// Feed side (its own thread, or process(now) called by a test with a simulated clock):
//   counters   cumulative deadline misses, late commands, watchdog state, telemetry lost
//              (k gaps), controller overruns/missed samples — over EVERY sample, not the decimated
//              ones, so decimation never hides a miss; a sample at or below the newest k is
//              dropped (the stream stays monotonic in k);
//   decimate   a token bucket of `max_points_per_second` (burst ≤ `burst_points`): from the n
//              samples ready in a tick, m ≤ tokens evenly spaced ones are sent, always including
//              the newest; points sent over T seconds ≤ burst_points + rate·T (+1 at the end);
//   latency    a histogram and nearest-rank p50/p99/max over every sample, sent once a second;
//   clients    each client has a bounded queue of serialised SSE messages; a client whose queue
//              exceeds `max_client_bytes` (it does not read fast enough) is dropped: the feed
//              never waits for a client, and a client never waits for the producer.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dashboard/bounded_queue.hpp"
#include "dashboard/series.hpp"

namespace doblab::runtime {
struct JoinedSample;  // core/runtime/monitor_engine.hpp (not included: no Eigen in the page's headers)
}

namespace doblab::dashboard {

// One joined sample as the page needs it (from runtime::JoinedSample).
struct FeedSample {
  std::int64_t k = 0;
  double t = 0.0;
  double q_ref = kNaN;           // rad
  double q = 0.0;                // rad
  double current = kNaN;         // A, commanded (held without a controller sample yet)
  double current_applied = 0.0;  // A
  double tau_dis = 0.0;          // N·m
  double tau_hat = kNaN;         // N·m
  double latency_us = -1.0;      // state stamp → command effective; < 0: none
  std::uint8_t plant_flags = 0;  // bit0 deadline miss, bit1 watchdog active, bit2 late command applied
  std::uint8_t controller_flags = 0;  // bit0 overrun, bit1 missed sample(s) before this one
  bool has_controller = false;
  double arm_q1 = kNaN, arm_q2 = kNaN;  // a planar_2r arm: both joints' q at k (NaN: not an arm)

  static FeedSample of(const runtime::JoinedSample& j, bool controller_seen);
};

struct FeedEvent {
  std::int64_t k = 0;
  std::string source;
  std::string kind;
  std::string detail;  // JSON text (or free text)
};

struct FeedConfig {
  double max_points_per_second = 200.0;  // per client (every client receives the same stream)
  double burst_points = 40.0;
  double tick_s = 0.1;
  std::size_t ring_capacity = 1u << 16;
  std::size_t max_client_bytes = 1u << 20;
  std::size_t max_clients = 8;
  std::size_t history_points = 8000;  // sent to a client that connects mid-run
  double stats_period_s = 1.0;
};

struct FeedStats {
  std::int64_t samples_pushed = 0;
  std::int64_t events_pushed = 0;
  std::int64_t overflow = 0;        // records the ring had no room for
  std::int64_t samples_joined = 0;  // samples processed by the feed
  std::int64_t points_sent = 0;     // decimated points sent (each client gets all of them)
  std::int64_t clients = 0;
  std::int64_t clients_dropped = 0;
};

// One subscriber: serialised SSE messages waiting to be written by its HTTP thread.
class FeedClient {
 public:
  explicit FeedClient(std::size_t max_bytes) : max_bytes_(max_bytes) {}
  // Appends one message; false (and the client is dropped) when it would exceed max_bytes.
  bool offer(const std::string& message);
  // Appends without the limit: the primer (meta, history, events so far) of a new client. The
  // limit is raised by its size until the client has read it.
  void prime(const std::string& message);
  // Waits up to `timeout` for messages and moves them all into `out` (concatenated).
  // Returns false once the client is dropped or closed and nothing is left.
  bool next(std::string& out, std::chrono::milliseconds timeout);
  void close();
  bool dropped() const { return dropped_.load(); }
  bool closed() const { return closed_.load(); }
  std::size_t queued_bytes() const;

 private:
  const std::size_t max_bytes_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::string> q_;
  std::size_t bytes_ = 0;
  std::size_t primer_bytes_ = 0;
  std::atomic<bool> dropped_{false};
  std::atomic<bool> closed_{false};
};

class LiveFeed {
 public:
  explicit LiveFeed(FeedConfig c = {});
  ~LiveFeed();
  LiveFeed(const LiveFeed&) = delete;
  LiveFeed& operator=(const LiveFeed&) = delete;

  // ---- producer side: lock-free, never blocks ----
  void push(const FeedSample& s);
  void push(const runtime::JoinedSample& j);  // one producer thread
  // The same, with a planar_2r arm's pose at the sample (both joints' q) for the page's drawing.
  void push(const runtime::JoinedSample& j, double arm_q1, double arm_q2);
  void push_event(FeedEvent e);

  // Run metadata (name, run id, mode, T_s, x, prediction…): a setup call, not per sample.
  void set_meta(nlohmann::json meta);
  // The sessions live on the domain (the session picker): [{run_id, name, mode, k, samples,
  // host, state, watched, dashboard}…]; sent as an SSE "sessions" message when it changed, and
  // to every client that connects later. Called about once a second, not per sample.
  void set_sessions(nlohmann::json sessions);

  // ---- feed side ----
  void start();  // the feed thread: process(monotonic seconds) every tick
  void stop();   // final process(), then every client is closed
  void process(double now_s);

  // nullptr when max_clients are connected. The client starts with meta, history, events, stats.
  std::shared_ptr<FeedClient> subscribe();
  FeedStats stats() const;
  const FeedConfig& config() const { return c_; }

 private:
  void drain(std::vector<SeriesPoint>& ready);
  void broadcast(const std::string& message);
  void flush_final();
  std::string stats_message();
  std::string meta_message();

  const FeedConfig c_;
  BoundedQueue<FeedSample> ring_;
  bool controller_seen_ = false;  // producer side: no q_ref/I/τ̂ before the first controller sample
  BoundedQueue<FeedEvent> events_;
  std::atomic<std::int64_t> pushed_{0}, events_pushed_{0}, overflow_{0};

  // feed-thread state (process() is serialised by work_m_)
  std::mutex work_m_;
  std::int64_t misses_ = 0, late_ = 0, overruns_ = 0, ctrl_missed_ = 0, received_ = 0;
  std::int64_t first_k_ = -1, max_k_ = -1;
  std::int64_t duplicates_ = 0;  // plant samples at or below the newest k already joined
  double tokens_ = 0.0;
  std::optional<SeriesPoint> last_unsent_;  // newest sample not sent for lack of tokens
  double last_now_ = -1.0;
  double next_stats_ = 0.0;
  bool stats_dirty_ = false;
  LatencyStats latency_;
  nlohmann::json counters_ = nlohmann::json::object();
  std::atomic<std::int64_t> joined_{0}, points_sent_{0}, clients_dropped_{0};

  // shared with subscribe()
  mutable std::mutex clients_m_;
  std::vector<std::shared_ptr<FeedClient>> clients_;
  std::vector<SeriesPoint> history_;
  std::vector<std::string> event_messages_;
  std::string last_stats_;
  nlohmann::json meta_ = nlohmann::json::object();
  nlohmann::json sessions_ = nlohmann::json::array();
  std::int64_t seq_ = 0;

  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> stopped_{false};
};

}  // namespace doblab::dashboard
