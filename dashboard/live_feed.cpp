#include "dashboard/live_feed.hpp"

#include <algorithm>
#include <cmath>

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

LiveFeed::LiveFeed(FeedConfig c)
    : c_(c), ring_(c.ring_capacity), events_(1024), ctrl_slots_(1u << 14) {
  for (auto& s : ctrl_slots_) s.k = -1;
  tokens_ = c_.burst_points;
}

LiveFeed::~LiveFeed() { stop(); }

void LiveFeed::push_plant(const PlantPoint& p) {
  Item it;
  it.kind = Item::plant;
  it.p = p;
  if (ring_.try_push(it)) {
    plant_pushed_.fetch_add(1, std::memory_order_relaxed);
  } else {
    overflow_.fetch_add(1, std::memory_order_relaxed);
  }
}

void LiveFeed::push_controller(const ControllerPoint& c) {
  Item it;
  it.kind = Item::controller;
  it.c = c;
  if (ring_.try_push(it)) {
    controller_pushed_.fetch_add(1, std::memory_order_relaxed);
  } else {
    overflow_.fetch_add(1, std::memory_order_relaxed);
  }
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

void LiveFeed::drain(double now_s) {
  // At most one ring's worth per tick: a producer faster than the feed cannot starve it.
  for (std::size_t n = 0; n < ring_.capacity(); ++n) {
    auto it = ring_.try_pop();
    if (!it) break;
    if (it->kind == Item::plant) {
      pending_.push_back({it->p, now_s});
    } else {
      const auto& c = it->c;
      if (c.k < 0) continue;
      ctrl_slots_[static_cast<std::size_t>(c.k) & (ctrl_slots_.size() - 1)] = c;
      ctrl_max_k_ = std::max(ctrl_max_k_, c.k);
      if (c.flags & 1) ++overruns_;
      if (c.flags & 2) ++ctrl_missed_;
    }
  }
}

void LiveFeed::join(double now_s, std::vector<SeriesPoint>& ready) {
  while (!pending_.empty()) {
    const Pending& pd = pending_.front();
    const PlantPoint& p = pd.p;
    if (p.k > ctrl_max_k_ && now_s - pd.arrived_s < c_.join_wait_s) break;  // wait for its controller half
    if (p.k <= max_k_) {  // a sample already shown (a resent batch): the stream stays monotonic in k
      ++duplicates_;
      pending_.pop_front();
      continue;
    }
    const ControllerPoint& slot = ctrl_slots_[static_cast<std::size_t>(std::max<std::int64_t>(p.k, 0)) &
                                              (ctrl_slots_.size() - 1)];
    if (slot.k == p.k) {
      ctrl_held_ = slot;
      have_ctrl_ = true;
    }
    SeriesPoint s;
    s.k = p.k;
    s.t = p.t;
    s.q = p.q;
    s.current_applied = p.current_applied;
    s.tau_dis = p.tau_dis;
    s.latency_us = p.latency_us >= 0.0 ? p.latency_us : kNaN;
    if (have_ctrl_) {  // the last command computed at or before k (held, as in trajectory.csv)
      s.q_ref = ctrl_held_.q_ref;
      s.current = ctrl_held_.current;
      s.tau_hat = ctrl_held_.tau_hat;
    }
    ++received_;
    joined_.fetch_add(1, std::memory_order_relaxed);
    if (first_k_ < 0) first_k_ = p.k;
    max_k_ = std::max(max_k_, p.k);
    misses_ += (p.flags & 1) != 0;
    late_ += (p.flags & 4) != 0;
    s.misses = misses_;
    s.late = late_;
    s.watchdog = (p.flags & 2) ? 1 : 0;
    s.lost = std::max<std::int64_t>(0, (max_k_ - first_k_ + 1) - received_);
    s.overruns = overruns_;
    s.ctrl_missed = ctrl_missed_;
    latency_.add(s.latency_us);
    stats_dirty_ = true;
    ready.push_back(s);
    pending_.pop_front();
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
  drain(now_s);
  std::vector<SeriesPoint> ready;
  join(now_s, ready);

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
  for (std::size_t i : pick_evenly(ready.size(), m)) send.push_back(ready[i]);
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
      while (history_.size() > c_.history_points) {  // halve, keeping the newest point
        std::vector<SeriesPoint> h;
        for (std::size_t i : pick_evenly(history_.size(), history_.size() / 2)) h.push_back(history_[i]);
        history_.swap(h);
      }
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
    while (running_.load()) {
      process(monotonic_s());
      std::this_thread::sleep_for(std::chrono::duration<double>(c_.tick_s));
    }
  });
}

void LiveFeed::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
  if (stopped_.exchange(true)) return;
  // Everything still pending is joined without waiting for controller halves (on the clock that
  // drove process(), so a test's simulated clock is not mixed with the monotonic one).
  double now = 0.0;
  {
    std::lock_guard<std::mutex> work(work_m_);
    now = last_now_ >= 0.0 ? last_now_ : monotonic_s();
  }
  process(now + c_.join_wait_s + 1e-3);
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
  s.plant_pushed = plant_pushed_.load();
  s.controller_pushed = controller_pushed_.load();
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
