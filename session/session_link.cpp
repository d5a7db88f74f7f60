#include "session/session_link.hpp"
#include "core/base/number_text.hpp"
#include "core/base/thread_name.hpp"
#include "core/base/utf8.hpp"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <map>
#include <thread>
#include <utility>

namespace doblab::transport {

SessionIdentity SessionIdentity::of(const Scenario& s, std::uint64_t run_id) {
  SessionIdentity id;
  id.run_id = run_id;
  id.canonical = runtime::canonical_text(s);
  id.digest = runtime::digest_of(id.canonical);
  return id;
}

namespace {
std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}
}  // namespace

SessionAnnouncer::SessionAnnouncer(Participant& p, const Scenario& s, const SessionIdentity& id)
    : writer_(p, SessionTopic::name, SessionTopic::writer_qos(), Scope::default_partition),
      progress_writer_(p, ProgressTopic::name, ProgressTopic::writer_qos()) {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  msg_.run_id(id.run_id);
  msg_.name(s.name);
  msg_.mode(to_string(s.mode));
  msg_.digest(id.digest);
  msg_.scenario(id.canonical);
  msg_.partition(id.partition());
  msg_.host(host_name());
  msg_.sample_time(s.sample_time);
  msg_.samples(s.samples());
  msg_.k(0);
  msg_.start_unix_ns(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec);
  msg_.state("running");
  writer_.write(msg_);
  progress_.run_id(id.run_id);
}

void SessionAnnouncer::progress(std::int64_t k, const char* state) {
  std::lock_guard<std::mutex> lock(m_);
  progress_.k(k);
  progress_.state(state);
  progress_.stamp_ns(monotonic_ns());
  progress_writer_.write(progress_);
  if (msg_.state() != state) {  // a state change: the late joiners' announcement says so too
    msg_.k(k);
    msg_.state(state);
    writer_.write(msg_);
    // Rare (start and end): the plant exits right after `finished`, so let the readers have it.
    writer_.wait_acknowledged(std::chrono::milliseconds(500));
  }
}

void SessionAnnouncer::start_progress(std::chrono::milliseconds period) {
  thread_ = std::thread([this, period] {
    name_this_thread("doblab.progress");
    sched_param normal{};  // a realtime plant's threads start SCHED_FIFO; this one must not
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    while (!stop_.load()) {
      progress(k_.load(std::memory_order_relaxed));
      std::this_thread::sleep_for(period);
    }
  });
}

void SessionAnnouncer::stop_progress() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ProgressBook::take(const Participant& p, ProgressReader& r) {
  msg::Progress g;
  eprosima::fastdds::dds::SampleInfo info;
  while (r.take(g, info)) {
    if (p.peers().alive_members("plant", g.run_id()) == 0) continue;
    const auto key = std::make_pair(g.run_id(), writer_prefix(info));
    const auto it = newest_.find(key);
    if (it != newest_.end()) {
      it->second = std::max(it->second, g.k());
    } else if (newest_.size() < kMaxEntries) {
      newest_.emplace(key, g.k());
    }
  }
}

std::int64_t ProgressBook::k_of(const Participant& p, const msg::Session& s) const {
  std::vector<GuidPrefix> plants;  // whose progress counts: the session's plants, not a stranger
  p.peers().members("plant", s.run_id(), s.digest(), plants);
  std::int64_t k = s.k();
  for (const auto& w : plants) {
    const auto it = newest_.find({s.run_id(), w});
    if (it != newest_.end()) k = std::max(k, it->second);
  }
  return k;
}

std::vector<msg::Session> read_sessions(Participant& p, std::chrono::milliseconds wait, bool with_progress) {
  SessionReader r(p, SessionTopic::name, SessionTopic::reader_qos(), nullptr, Scope::default_partition);
  // Unkeyed: one history for every plant's progress, taken every 20 ms (64 >> plants × 10).
  std::optional<ProgressReader> pr;
  if (with_progress) pr.emplace(p, ProgressTopic::name, ProgressTopic::reader_qos(64), nullptr, Scope::every_session);
  std::map<std::uint64_t, msg::Session> latest;
  ProgressBook progress;
  const auto end = std::chrono::steady_clock::now() + wait;
  while (std::chrono::steady_clock::now() < end) {
    r.wait(std::chrono::milliseconds(20));
    msg::Session s;
    while (r.take(s)) latest[s.run_id()] = s;
    if (pr) progress.take(p, *pr);
  }
  std::vector<msg::Session> out;
  for (auto& [id, s] : latest) {
    // Alive: announced, not finished, and its plant's participant still live on the domain.
    if (s.state() == "finished" || p.peers().alive_members("plant", id) == 0) continue;
    if (pr) s.k(progress.k_of(p, s));
    out.push_back(s);
  }
  return out;
}

msg::Session join_session(Participant& p, const SessionIdentity& ours, std::chrono::milliseconds timeout,
                          const char* program) {
  SessionReader r(p, SessionTopic::name, SessionTopic::reader_qos(), nullptr, Scope::default_partition);
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    r.wait(std::chrono::milliseconds(20));
    msg::Session s;
    while (r.take(s)) {
      if (s.run_id() != ours.run_id) continue;
      if (s.digest() != ours.digest || s.scenario() != ours.canonical) {
        const auto d = runtime::first_difference(ours.canonical, s.scenario());
        throw SessionError(std::string(program) + ": the session " + runtime::run_id_text(s.run_id()) +
                           " runs another scenario: first difference at '" + (d ? d->key : "?") + "': ours " +
                           (d ? d->ours : "?") + ", the plant's " + (d ? d->theirs : "?"));
      }
      return s;
    }
  }
  std::string seen;
  for (const std::string& line : describe_domain(p, ours)) seen += "\n  seen: " + line;
  throw NoPeerError(std::string(program) + ": no plant announced session " + runtime::run_id_text(ours.run_id) +
                    " within " + write_number_text(static_cast<double>(timeout.count()) / 1000.0) + " s" +
                    (p.security() ? " (secure)" : " (unsecured)") +
                    (seen.empty() ? "\n  nobody else was seen on the domain (the peers' DDS profile, network.profile, or a firewall)" : seen));
}

namespace {
// Whose credentials a lobby uses (it only reads doblab/session): the node's own, or the
// launcher's for `doblab run`.
std::string lobby_role(const std::string& program) {
  const std::string node = "doblab-";
  return program.rfind(node, 0) == 0 ? program.substr(node.size()) : "launcher";
}
}  // namespace

std::uint64_t find_run_id(const Scenario& s, std::chrono::milliseconds timeout, const char* program) {
  Participant lobby(s.network.domain, s.network.profile, std::string(program) + "-lobby", "", "",
                    credentials(s.network.security, lobby_role(program), s.network.domain));
  const auto end = std::chrono::steady_clock::now() + timeout;
  std::vector<msg::Session> live;
  while (live.empty() && std::chrono::steady_clock::now() < end) {
    live = read_sessions(lobby, std::chrono::milliseconds(500));
  }
  if (live.empty()) {
    throw NoPeerError(std::string(program) + ": no doblab session on domain " + std::to_string(s.network.domain) +
                         " within " + write_number_text(static_cast<double>(timeout.count()) / 1000.0) + " s");
  }
  if (live.size() > 1) {
    std::string ids;
    for (const auto& l : live) ids.append(" ").append(runtime::run_id_text(l.run_id())).append(" (").append(l.name()).append(")");
    throw SessionError(std::string(program) + ": several sessions on domain " + std::to_string(s.network.domain) +
                       ":" + ids + "; choose one with --run-id");
  }
  return live.front().run_id();
}

}  // namespace doblab::transport

namespace doblab::transport {

namespace {
// What a stranger announced, safe to print: control characters escaped, at most 64 bytes.
std::string shown(const std::string& announced) { return printable(announced.substr(0, 64)); }

// One peer against our session: "'doblab-controller' (controller): this session".
std::string describe_peer(const PeerInfo& peer, const SessionIdentity& ours, bool we_are_secure) {
  std::string line;
  if (peer.unauthorized) {
    line = "a participant that failed DDS Security authentication";
    if (!peer.name.empty()) line.append(" ('").append(shown(peer.name)).append("')");
    if (we_are_secure) line += ": unsecured, or credentials of another PKI (network.security)";
    return line;
  }
  line.append("'").append(shown(peer.name)).append("'");
  if (!peer.tag) return line + ": not a doblab node";
  line.append(" (").append(shown(peer.tag->role)).append(")");
  if (peer.tag->run_id != ours.run_id) {
    line += ": another session " + runtime::run_id_text(peer.tag->run_id);
  } else if (peer.tag->digest != ours.digest) {
    line += ": this session but another scenario (digest " + shown(peer.tag->digest.substr(0, 12)) + ", ours " +
            ours.digest.substr(0, 12) + ")";
  } else {
    line += ": this session";
  }
  if (peer.secure != we_are_secure) {
    line += peer.secure ? "; it is secure and we are not (network.security.enabled on one side only)"
                        : "; it is unsecured and we are secure (network.security.enabled on one side only)";
  }
  if (!peer.alive) line += "; gone";
  return line;
}
}  // namespace

std::vector<std::string> describe_domain(const Participant& p, const SessionIdentity& ours) {
  std::vector<std::string> lines;
  const GuidPrefix self = p.prefix();
  for (const PeerInfo& peer : p.peers().snapshot()) {
    if (peer.prefix == self) continue;
    lines.push_back(describe_peer(peer, ours, p.security().has_value()));
  }
  return lines;
}

}  // namespace doblab::transport
