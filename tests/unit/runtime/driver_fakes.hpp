// In-process ports for the driver tests (core/runtime/*_driver.hpp; not a test file itself): a
// fake clock whose time moves only when a driver sleeps or waits, inboxes of arrivals scheduled
// at clock times, and recorders of what the drivers send.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/runtime/plant_engine.hpp"
#include "core/runtime/plant_ports.hpp"
#include "core/runtime/ports.hpp"

namespace doblab::test {

struct FakeClock : runtime::Clock {
  std::int64_t now = 0;
  std::function<std::int64_t(std::int64_t deadline)> late;  // extra lateness of a wake-up
  std::function<bool()> stop;
  std::vector<std::int64_t> sleeps;  // the deadlines asked for
  std::int64_t now_ns() override { return now; }
  void sleep_until_ns(std::int64_t d) override {
    sleeps.push_back(d);
    now = std::max(now, d) + (late ? late(d) : 0);
  }
  bool stop_requested() override { return stop && stop(); }
};

inline const runtime::WriterId kMember{1}, kOther{2}, kStranger{9};

// The session's members of a role (trusted); alive() as the test says.
struct FakePeers : runtime::PeerTrust {
  FakePeers() : members(2) {
    members[0] = kMember;
    members[1] = kOther;
  }
  std::vector<runtime::WriterId> members;
  std::function<bool()> alive = [] { return true; };
  bool trusted(const runtime::WriterId& w) override {
    return std::find(members.begin(), members.end(), w) != members.end();
  }
  bool any_alive() override { return alive(); }
};

// Arrivals at given clock times, handed out in arrival order once the clock has reached them;
// wait() moves the clock to the next arrival or by the whole timeout.
template <class Msg>
struct ScheduledInbox : runtime::Inbox<Msg>, runtime::BatchInbox<Msg> {
  explicit ScheduledInbox(FakeClock& c) : clock(c) {}
  void add(const Msg& m, std::int64_t at_ns, const runtime::WriterId& w = kMember) {
    runtime::Arrival<Msg> a{m, at_ns, w};
    queue.insert(std::upper_bound(queue.begin(), queue.end(), a,
                                  [](const auto& x, const auto& y) { return x.at_ns < y.at_ns; }),
                 a);
  }
  bool take(runtime::Arrival<Msg>& out) override {
    if (queue.empty() || queue.front().at_ns > clock.now) return false;
    out = queue.front();
    queue.pop_front();
    return true;
  }
  bool wait(std::int64_t timeout_ns) override {
    waits.push_back(timeout_ns);
    const std::int64_t end = clock.now + timeout_ns;
    if (!queue.empty() && queue.front().at_ns <= end) {
      clock.now = std::max(clock.now, queue.front().at_ns);
      return true;
    }
    clock.now = end;
    return false;
  }
  void take_all(std::vector<runtime::Arrival<Msg>>& out) override {
    out.clear();
    runtime::Arrival<Msg> a;
    while (take(a)) out.push_back(a);
  }
  FakeClock& clock;
  std::deque<runtime::Arrival<Msg>> queue;
  std::vector<std::int64_t> waits;  // the timeouts asked for
};

template <class M>
std::int64_t k_of(const M& m) {
  return m.k;
}
inline std::int64_t k_of(const runtime::TelemetryRecord& r) { return r.plant.k; }

// What leaves, in order; `then` runs after each (a fake peer answering).
template <class Msg>
struct Recorder : runtime::Outbox<Msg>, runtime::RecordSink<Msg> {
  void publish(const Msg& m) override { add(m); }
  void push(const Msg& m) override { add(m); }
  void add(const Msg& m) {
    sent.push_back(m);
    if (trace) trace->push_back(name + " " + std::to_string(k_of(m)));
    if (then) then(m);
  }
  std::vector<Msg> sent;
  std::function<void(const Msg&)> then;
  std::vector<std::string>* trace = nullptr;  // shared by several recorders: the order of calls
  std::string name;
};

struct EventLog : runtime::EventSink {
  std::vector<std::pair<std::string, std::int64_t>> events;
  void event(const std::string& kind, std::int64_t k, const std::string&) override { events.push_back({kind, k}); }
  int count(const std::string& kind) const {
    return static_cast<int>(std::count_if(events.begin(), events.end(), [&](const auto& e) { return e.first == kind; }));
  }
  std::int64_t first_k(const std::string& kind) const {
    for (const auto& e : events) {
      if (e.first == kind) return e.second;
    }
    return -1;
  }
};

struct Progress : runtime::ProgressSink {
  std::vector<std::int64_t> ks;
  void set_k(std::int64_t k) override { ks.push_back(k); }
};

}  // namespace doblab::test
