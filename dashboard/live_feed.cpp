#include "dashboard/live_feed.hpp"
#include "core/base/thread_name.hpp"

#include <algorithm>
#include <cmath>

#include "core/runtime/monitor_engine.hpp"

namespace doblab::dashboard {

using nlohmann::json;

// ---------------- FeedClient ----------------

bool FeedClient::offer(const std::string& message) {
  {
    std::lock_guard<std::mutex> l(m_);
    if (dropped_ || closed_) return false;
    if (bytes_ + message.size() > max_bytes_ + primer_bytes_) {
      dropped_ = true;  // too slow: its backlog is discarded and its HTTP thread ends the stream
      q_.clear();
      bytes_ = 0;
    } else {
      q_.push_back(message);
      bytes_ += message.size();
    }
  }
  cv_.notify_all();
  return !dropped_;
}

bool FeedClient::next(std::string& out, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> l(m_);
  cv_.wait_for(l, timeout, [&] { return !q_.empty() || dropped_ || closed_; });
  if (dropped_) return false;
  out.clear();
  for (auto& s : q_) out += s;
  q_.clear();
  bytes_ = 0;
  primer_bytes_ = 0;
  return !(closed_ && out.empty());
}

void FeedClient::prime(const std::string& message) {
  {
    std::lock_guard<std::mutex> l(m_);
    q_.push_back(message);
    bytes_ += message.size();
    primer_bytes_ += message.size();
  }
  cv_.notify_all();
}

void FeedClient::close() {
  closed_ = true;
  cv_.notify_all();
}

std::size_t FeedClient::queued_bytes() const {
  std::lock_guard<std::mutex> l(m_);
  return bytes_;
}

// ---------------- LiveFeed ----------------

FeedSample FeedSample::of(const runtime::JoinedSample& j, bool controller_seen) {
  FeedSample f;
  f.k = j.row.k;
  f.t = j.row.t;
  f.q = j.row.q;
  f.current_applied = j.row.current_applied;
  f.tau_dis = j.row.tau_dis;
  if (controller_seen) {  // held values, as in trajectory.csv
    f.q_ref = j.row.q_ref;
    f.current = j.row.current;
    f.tau_hat = j.row.tau_dis_hat;
  }
  f.latency_us = j.command_latency_ns >= 0 ? static_cast<double>(j.command_latency_ns) / 1e3 : -1.0;
  f.plant_flags = j.plant_flags;
  f.controller_flags = j.has_controller ? j.controller_flags : 0;
  f.has_controller = j.has_controller;
  return f;
}

LiveFeed::LiveFeed(FeedConfig c) : c_(c), ring_(c.ring_capacity), events_(1024) { tokens_ = c_.burst_points; }

LiveFeed::~LiveFeed() { stop(); }

void LiveFeed::push(const FeedSample& s) {
  if (ring_.try_push(s)) {
    pushed_.fetch_add(1, std::memory_order_relaxed);
  } else {
    overflow_.fetch_add(1, std::memory_order_relaxed);
  }
}

void LiveFeed::push(const runtime::JoinedSample& j) { push(j, kNaN, kNaN); }

void LiveFeed::push(const runtime::JoinedSample& j, double arm_q1, double arm_q2) {
  controller_seen_ = controller_seen_ || j.has_controller;
  FeedSample f = FeedSample::of(j, controller_seen_);
  f.arm_q1 = arm_q1;
  f.arm_q2 = arm_q2;
  push(f);
}

void LiveFeed::push_event(FeedEvent e) {
  if (events_.try_push(std::move(e))) {
    events_pushed_.fetch_add(1, std::memory_order_relaxed);
  } else {
    overflow_.fetch_add(1, std::memory_order_relaxed);
  }
}

void LiveFeed::set_meta(json meta) {
  std::string msg;
  {
    std::lock_guard<std::mutex> l(clients_m_);
    meta_ = std::move(meta);
    msg = sse_message("meta", meta_.dump(), ++seq_);
  }
  broadcast(msg);
}

void LiveFeed::set_sessions(json sessions) {
  std::string msg;
  {
    std::lock_guard<std::mutex> l(clients_m_);
    if (sessions == sessions_) return;
    sessions_ = std::move(sessions);
    msg = sse_message("sessions", sessions_.dump(), ++seq_);
  }
  broadcast(msg);
}

void LiveFeed::drain(std::vector<SeriesPoint>& ready) {
  // At most one ring's worth per tick: a producer faster than the feed cannot starve it.
  for (std::size_t n = 0; n < ring_.capacity(); ++n) {
    auto it = ring_.try_pop();
    if (!it) break;
    const FeedSample& p = *it;
    if (p.k <= max_k_) {  // a sample already shown: the stream stays monotonic in k
      ++duplicates_;
      continue;
    }
    SeriesPoint s;
    s.k = p.k;
    s.t = p.t;
    s.q = p.q;
    s.q_ref = p.q_ref;
    s.current = p.current;
    s.tau_hat = p.tau_hat;
    s.current_applied = p.current_applied;
    s.tau_dis = p.tau_dis;
    s.latency_us = p.latency_us >= 0.0 ? p.latency_us : kNaN;
    s.arm_q1 = p.arm_q1;
    s.arm_q2 = p.arm_q2;
    if (p.controller_flags & 1) ++overruns_;
    if (p.controller_flags & 2) ++ctrl_missed_;
    ++received_;
    joined_.fetch_add(1, std::memory_order_relaxed);
    if (first_k_ < 0) first_k_ = p.k;
    max_k_ = p.k;
    misses_ += (p.plant_flags & 1) != 0;
    late_ += (p.plant_flags & 4) != 0;
    s.misses = misses_;
    s.late = late_;
    s.watchdog = (p.plant_flags & 2) ? 1 : 0;
    s.lost = std::max<std::int64_t>(0, (max_k_ - first_k_ + 1) - received_);
    s.overruns = overruns_;
    s.ctrl_missed = ctrl_missed_;
    latency_.add(s.latency_us);
    stats_dirty_ = true;
    ready.push_back(s);
  }
}

void LiveFeed::broadcast(const std::string& message) {
  std::lock_guard<std::mutex> l(clients_m_);
  for (auto it = clients_.begin(); it != clients_.end();) {
    if (!(*it)->offer(message)) {
      if ((*it)->dropped()) clients_dropped_.fetch_add(1);
      it = clients_.erase(it);
    } else {
      ++it;
    }
  }
}

std::string LiveFeed::stats_message() {
  json j = latency_.json();
  j["deadline_misses"] = misses_;
  j["late"] = late_;
  j["samples"] = received_;
  j["lost"] = std::max<std::int64_t>(0, max_k_ < 0 ? 0 : (max_k_ - first_k_ + 1) - received_);
  j["overruns"] = overruns_;
  j["feed_duplicates"] = duplicates_;
  j["feed_overflow"] = overflow_.load();
  j["points_sent"] = points_sent_.load();
  j["counters"] = counters_;
  return j.dump();
}

void LiveFeed::process(double now_s) {
  std::lock_guard<std::mutex> work(work_m_);
  std::vector<SeriesPoint> ready;
  drain(ready);

  // Events: every one is sent (they are rare and they are what a person looks for).
  std::vector<std::string> ev_msgs;
  while (auto e = events_.try_pop()) {
    json d = json::parse(e->detail, nullptr, false);
    json j{{"k", e->k}, {"source", e->source}, {"kind", e->kind}, {"detail", d.is_discarded() ? json(e->detail) : d}};
    if (e->kind == "end" && j["detail"].is_object()) {  // the nodes' end records carry the counters by reason
      counters_[e->source] = j["detail"];
      stats_dirty_ = true;
    }
    ev_msgs.push_back(j.dump());
  }

  // Token bucket: rate·dt tokens per tick, at most burst_points banked.
  if (last_now_ >= 0.0) tokens_ = std::min(c_.burst_points, tokens_ + c_.max_points_per_second * (now_s - last_now_));
  last_now_ = now_s;
  std::vector<SeriesPoint> send;
  const auto m = static_cast<std::size_t>(std::floor(std::max(0.0, tokens_)));
  if (m > 0) send = decimate_m4(ready, m);  // every extreme of the tick kept (series.hpp)
  tokens_ -= static_cast<double>(send.size());
  if (send.empty() && !ready.empty()) last_unsent_ = ready.back();
  if (!send.empty()) last_unsent_.reset();

  std::vector<std::string> out;
  {
    std::lock_guard<std::mutex> l(clients_m_);
    for (const auto& e : ev_msgs) {
      event_messages_.push_back(sse_message("event", e, ++seq_));
      out.push_back(event_messages_.back());
    }
    if (!send.empty()) {
      history_.insert(history_.end(), send.begin(), send.end());
      // halve, keeping the newest point and every extreme (series.hpp)
      if (history_.size() > c_.history_points) history_ = decimate_m4(history_, c_.history_points / 2);
      out.push_back(sse_message("samples", series_json(send).dump(), ++seq_));
      points_sent_.fetch_add(static_cast<std::int64_t>(send.size()));
    }
    if (stats_dirty_ && now_s >= next_stats_) {
      last_stats_ = sse_message("stats", stats_message(), ++seq_);
      out.push_back(last_stats_);
      next_stats_ = now_s + c_.stats_period_s;
      stats_dirty_ = false;
    }
  }
  for (const auto& msg : out) broadcast(msg);
}

void LiveFeed::flush_final() {
  // At the end the newest sample is sent even without tokens, so the page ends where the run did.
  std::lock_guard<std::mutex> work(work_m_);
  std::vector<std::string> out;
  {
    std::lock_guard<std::mutex> l(clients_m_);
    if (last_unsent_) {
      history_.push_back(*last_unsent_);
      out.push_back(sse_message("samples", series_json({*last_unsent_}).dump(), ++seq_));
      points_sent_.fetch_add(1);
      last_unsent_.reset();
    }
    last_stats_ = sse_message("stats", stats_message(), ++seq_);
    out.push_back(last_stats_);
    out.push_back(sse_message("end", "{}", ++seq_));
  }
  for (const auto& msg : out) broadcast(msg);
}

static double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void LiveFeed::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    name_this_thread("doblab.live");
    while (running_.load()) {
      process(monotonic_s());
      std::this_thread::sleep_for(std::chrono::duration<double>(c_.tick_s));
    }
  });
}

void LiveFeed::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
  if (stopped_.exchange(true)) return;
  // Everything still in the ring is sent (on the clock that drove process(), so a test's
  // simulated clock is not mixed with the monotonic one).
  double now = 0.0;
  {
    std::lock_guard<std::mutex> work(work_m_);
    now = last_now_ >= 0.0 ? last_now_ : monotonic_s();
  }
  process(now + c_.tick_s);
  flush_final();
  std::lock_guard<std::mutex> l(clients_m_);
  for (auto& c : clients_) c->close();
  clients_.clear();
}

std::shared_ptr<FeedClient> LiveFeed::subscribe() {
  std::lock_guard<std::mutex> l(clients_m_);
  if (clients_.size() >= c_.max_clients) return nullptr;
  auto client = std::make_shared<FeedClient>(c_.max_client_bytes);
  client->prime(sse_message("meta", meta_.dump(), seq_));
  if (!sessions_.empty()) client->prime(sse_message("sessions", sessions_.dump(), seq_));
  if (!history_.empty()) client->prime(sse_message("samples", series_json(history_).dump(), seq_));
  for (const auto& e : event_messages_) client->prime(e);
  if (!last_stats_.empty()) client->prime(last_stats_);
  if (stopped_) {
    client->prime(sse_message("end", "{}", seq_));
    client->close();
    return client;
  }
  clients_.push_back(client);
  return client;
}

FeedStats LiveFeed::stats() const {
  FeedStats s;
  s.samples_pushed = pushed_.load();
  s.events_pushed = events_pushed_.load();
  s.overflow = overflow_.load();
  s.points_sent = points_sent_.load();
  s.clients_dropped = clients_dropped_.load();
  std::lock_guard<std::mutex> l(clients_m_);
  s.clients = static_cast<std::int64_t>(clients_.size());
  s.samples_joined = joined_.load();
  return s;
}

}  // namespace doblab::dashboard
