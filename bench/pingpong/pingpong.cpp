// doblab-pingpong: the bare Fast DDS baseline of `doblab bench`.
//
// Two processes, the same generated types (doblab::msg::State out, doblab::msg::Command back),
// the same participant profile (transport::Participant, "loopback") and the same QoS as the loop
// topics (transport::loop_writer_qos / loop_reader_qos), on topics of their own
// ("doblab_bench/ping", "doblab_bench/pong") so that they never cross a real loop.
//
//   pong   replies to every State with a Command (same k, echo of the stamp) inside
//          on_data_available — the pattern of doblab-controller.
//   ping   waits for the reply with a WaitSet — the pattern of doblab-plant in lockstep.
//     --mode lockstep  N exchanges as fast as possible: exchanges/s and round-trip percentiles.
//                      --qos reliable|best_effort = the lockstep loop QoS with
//                      network.lockstep_qos = reliable|best_effort (keep-last 64); best-effort
//                      resends ping k after --resend-us so that a loss never hangs.
//     --mode periodic  at absolute deadlines t0 + j·T (clock_nanosleep TIMER_ABSTIME, scheduling
//                      set up as the plant: transport::setup_realtime_scheduling) publish a State
//                      stamped with the deadline; a listener stamps each pong's arrival (the
//                      structure of doblab-plant's realtime loop and command inbox; a WaitSet wait
//                      in the periodic thread gave multi-ms late wake-ups here).
//                      QoS = the realtime loop QoS with deadline = T. An overrun is a period whose
//                      pong is not back before the next deadline, or a wake-up more than T late.
//                      RTT is measured from the deadline (as doblab's command latency, whose state
//                      stamp is the deadline) and from the write, for every pong that came back,
//                      on time or late; rtt_on_time_us (censored) only for those back in time.
//   --session          the same loop with doblab's session machinery (docs/design.md §3), as the plant
//                      and controller have it: both participants carry peer tags (USER_DATA) and
//                      use the session's partition doblab.<run id>; the ping announces the session
//                      (transport::SessionAnnouncer, with its progress thread: every 20 ms in
//                      lockstep, 2 ms periodic, k stored per exchange) and accepts only replies
//                      of the session's controller (TrustedWriters); the pong joins the session
//                      (join_session: digest and scenario checked) and accepts only the plant's
//                      states. `doblab bench` compares it with the bare loop: the sessions cost.
//   --instances N      N instances per exchange (the keyed loop topics, axis 0 … N−1: the states of
//                      a robot's N joints, docs/design.md §12): the ping sends N states per k and
//                      the exchange (lockstep) or period (periodic) completes when all N pongs
//                      are back; periodic also counts the (period, instance) pairs without their
//                      pong before the next deadline (instance_miss_pct, a late wake-up: all N).
// ping prints one JSON line on stdout. Every wait is bounded; on a timeout both roles exit 1 with
// a message on stderr. Bad options exit 2.
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/base/number_text.hpp"
#include "transport/arrival_inbox.hpp"
#include "core/rundir/metrics.hpp"
#include "core/runtime/clock.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"
#include "session/session_link.hpp"

using namespace doblab;
using namespace doblab::transport;
using nlohmann::json;

namespace {

constexpr const char* kPingTopic = "doblab_bench/ping";
constexpr const char* kPongTopic = "doblab_bench/pong";
constexpr std::int64_t kStopK = -1;  // ping -> pong: the run is over

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

const char* kHelp =
    "usage: doblab-pingpong --role ping|pong --domain N [--qos reliable|best_effort]\n"
    "                       [--mode lockstep|periodic] [--count N] [--warmup N] [--period S]\n"
    "                       [--resend-us US] [--match-timeout S] [--timeout S] [--no-fifo] [--pki DIR]\n"
    "                       [--session] [--instances N]\n"
    "\n"
    "Bare Fast DDS ping-pong with doblab's types, loopback profile and loop QoS (the baseline of\n"
    "`doblab bench`). Both roles must use the same --domain, --qos, --mode and --period.\n"
    "  --count N        measured exchanges (lockstep) or periods (periodic); default 2000\n"
    "  --warmup N       unmeasured exchanges/periods first; default 100\n"
    "  --period S       periodic mode: the period T in s; default 1e-3\n"
    "  --resend-us US   best-effort lockstep: resend a ping not answered within US; default 2000\n"
    "  --match-timeout S  bound on discovery; default 15\n"
    "  --timeout S      bound on the whole process; default 120\n"
    "  --no-fifo        periodic mode: do not try SCHED_FIFO (timer slack 1 ns only)\n"
    "  --pki DIR        DDS Security with the PKI of scripts/make-pki.sh: ping as the plant, pong\n"
    "                   as the controller, on doblab/state and doblab/command in partition\n"
    "                   doblab.pingpong (what their permissions allow; docs/security.md)\n"
    "  --session        with doblab's sessions: peer tags, the session's partition, the ping's\n"
    "                   session announcement and progress, trust checks on every sample (both\n"
    "                   roles must give it)\n"
    "ping prints its result as one JSON line on stdout. Exit 0 ok, 1 timeout/failure, 2 usage.\n";

struct Options {
  std::string role;
  int domain = -1;
  bool reliable = true;
  bool periodic = false;
  long count = 2000;
  long warmup = 100;
  double period = 1e-3;
  double resend_us = 2000.0;
  double match_timeout = 15.0;
  double timeout = 120.0;
  bool try_fifo = true;
  std::string pki;  // DDS Security: the plant's (ping) and the controller's (pong) credentials
  bool session = false;
  int instances = 1;  // keyed instances per exchange (axis 0 … N−1)
};

// Secure: the loop topics and a doblab.* partition, as the permissions of the roles allow.
const char* ping_topic(const Options& o) { return o.pki.empty() ? kPingTopic : StateTopic::name; }
const char* pong_topic(const Options& o) { return o.pki.empty() ? kPongTopic : CommandTopic::name; }
std::optional<Credentials> security(const Options& o, const char* role) {
  return credentials(SecurityParams{!o.pki.empty(), o.pki}, role);
}

[[noreturn]] void usage(const std::string& msg) {
  std::cerr << "doblab-pingpong: " << msg << "\n\n" << kHelp;
  std::exit(2);
}

double number(const std::string& flag, const std::string& text) {
  const auto v = parse_finite_number(text);
  if (!v) usage(flag + ": expected a number, got '" + text + "'");
  return *v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kHelp;
      std::exit(0);
    } else if (a == "--role") {
      o.role = value();
    } else if (a == "--domain") {
      o.domain = static_cast<int>(number(a, value()));
    } else if (a == "--qos") {
      const std::string q = value();
      if (q != "reliable" && q != "best_effort") usage("--qos: expected reliable | best_effort, got '" + q + "'");
      o.reliable = q == "reliable";
    } else if (a == "--mode") {
      const std::string m = value();
      if (m != "lockstep" && m != "periodic") usage("--mode: expected lockstep | periodic, got '" + m + "'");
      o.periodic = m == "periodic";
    } else if (a == "--count") {
      o.count = static_cast<long>(number(a, value()));
    } else if (a == "--warmup") {
      o.warmup = static_cast<long>(number(a, value()));
    } else if (a == "--period") {
      o.period = number(a, value());
    } else if (a == "--resend-us") {
      o.resend_us = number(a, value());
    } else if (a == "--match-timeout") {
      o.match_timeout = number(a, value());
    } else if (a == "--timeout") {
      o.timeout = number(a, value());
    } else if (a == "--pki") {
      o.pki = value();
    } else if (a == "--no-fifo") {
      o.try_fifo = false;
    } else if (a == "--instances") {
      const double n = number(a, value());
      if (!(n >= 1 && n <= static_cast<double>(kMaxAxes) && n == std::floor(n))) usage("--instances: expected 1 to 64");
      o.instances = static_cast<int>(n);
    } else if (a == "--session") {
      o.session = true;
    } else {
      usage("unknown option '" + a + "'");
    }
  }
  if (o.role != "ping" && o.role != "pong") usage("--role ping | pong is required");
  if (o.domain < 0 || o.domain > 232) usage("--domain N (0..232) is required");
  if (o.count < 1 || o.count > 100'000'000) usage("--count must be in [1, 1e8]");
  if (o.warmup < 0 || o.warmup > 1'000'000) usage("--warmup must be in [0, 1e6]");
  if (!(o.period >= 1e-5 && o.period <= 1.0)) usage("--period must be in [1e-5, 1] s");
  if (!(o.resend_us >= 10.0 && o.resend_us <= 1e6)) usage("--resend-us must be in [10, 1e6]");
  if (!(o.match_timeout > 0.0 && o.match_timeout <= 600.0)) usage("--match-timeout must be in (0, 600] s");
  if (!(o.timeout > 0.0 && o.timeout <= 3600.0)) usage("--timeout must be in (0, 3600] s");
  if (o.periodic && o.reliable) o.reliable = false;  // the realtime loop QoS is best-effort
  return o;
}

// The QoS of the loop topics, from a scenario with the matching mode:
//   lockstep reliable    = mode lockstep, network.lockstep_qos reliable (keep-last 64);
//   lockstep best_effort = mode lockstep, network.lockstep_qos best_effort (keep-last 64);
//   periodic             = mode realtime, T_s = period (best-effort, keep-last 1, deadline T_s).
Scenario qos_scenario(const Options& o) {
  Scenario s;
  s.mode = o.periodic ? TimingMode::realtime : TimingMode::lockstep;
  s.sample_time = o.period;
  s.network.lockstep_qos = o.reliable ? LockstepQos::reliable : LockstepQos::best_effort;
  if (o.instances > 1) s.axes.resize(static_cast<std::size_t>(o.instances));  // the writers' instances
  return s;
}
eprosima::fastdds::dds::DataWriterQos writer_qos(const Options& o) { return loop_writer_qos(qos_scenario(o)); }
eprosima::fastdds::dds::DataReaderQos reader_qos(const Options& o) { return loop_reader_qos(qos_scenario(o)); }

// --session: both roles derive the same session (run id from the domain, the QoS scenario's
// canonical text and digest), so the pong's join check passes exactly when the options agree.
SessionIdentity session_identity(const Options& o) {
  return SessionIdentity::of(qos_scenario(o), 0x5e55'1000'0000'0000ULL + static_cast<std::uint64_t>(o.domain));
}
std::string tag(const Options& o, const SessionIdentity& id, const char* role) {
  return o.session ? runtime::encode_tag(id.tag(role)) : "";
}
std::string partition(const Options& o, const SessionIdentity& id) {
  if (o.session) return id.partition();
  return o.pki.empty() ? "" : "doblab.pingpong";
}

std::int64_t seconds_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

json pct_json(const std::vector<double>& v) {
  if (v.empty()) {
    return json{{"count", 0}, {"p50", nullptr}, {"p90", nullptr}, {"p99", nullptr},
                {"p99_9", nullptr}, {"max", nullptr}, {"mean", nullptr}};
  }
  const Percentiles p = percentiles(v);
  return json{{"count", p.count}, {"p50", p.p50}, {"p90", p.p90}, {"p99", p.p99},
              {"p99_9", p.p999}, {"max", p.max},  {"mean", p.mean}};
}

// ---------------------------------------------------------------- pong
class Pong : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit Pong(const Options& o)
      : o_(o),
        id_(session_identity(o)),
        dds_(o.domain, "loopback", "doblab-pingpong-pong", tag(o, id_, "controller"), partition(o, id_),
             security(o, "controller")),
        plants_(dds_, "plant", id_.run_id, id_.digest),
        w_(dds_, pong_topic(o), writer_qos(o)),
        r_(dds_, ping_topic(o), reader_qos(o), this) {}
  ~Pong() override { r_.get()->set_listener(nullptr); }

  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    msg::State st;
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (o_.session && !plants_.trusted(info)) {  // the controller's check: only the session's plant
        ++foreign_;
        continue;
      }
      if (st.k() == kStopK) {
        stop_ = true;
        continue;
      }
      reply_.axis(st.axis());
      reply_.k(st.k());
      reply_.current(st.q());
      reply_.state_stamp_ns(st.stamp_ns());
      reply_.stamp_ns(monotonic_ns());
      w_.write(reply_);
      replies_.fetch_add(1, std::memory_order_relaxed);
    }
  }

  int run() {
    const std::int64_t end = monotonic_ns() + seconds_ns(o_.timeout);
    const auto mt = std::chrono::milliseconds(static_cast<long>(o_.match_timeout * 1000));
    if (o_.session) join_session(dds_, id_, mt, "doblab-pingpong pong");  // as the controller does
    if (!r_.wait_for_match(1, mt) || !w_.wait_for_match(1, mt)) {
      std::cerr << "doblab-pingpong pong: no ping matched within " << o_.match_timeout << " s (domain " << o_.domain
                << ")\n";
      return 1;
    }
    // Runs until the ping says stop, or its endpoints go away, or the time bound passes.
    while (!stop_ && !g_stop) {
      if (r_.matched() == 0) break;
      if (monotonic_ns() > end) {
        std::cerr << "doblab-pingpong pong: time bound of " << o_.timeout << " s passed\n";
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    r_.get()->set_listener(nullptr);
    std::cerr << "doblab-pingpong pong: done: " << replies_.load() << " replies, " << foreign_ << " foreign\n";
    return 0;
  }

 private:
  const Options& o_;
  SessionIdentity id_;
  Participant dds_;
  TrustedWriters plants_;
  long foreign_ = 0;  // listener thread only
  CommandWriter w_;
  std::atomic<bool> stop_{false};
  std::atomic<long> replies_{0};
  msg::Command reply_;
  StateReader r_;  // last: its listener may fire as soon as it exists
};

// ---------------------------------------------------------------- ping
class Ping {
 public:
  explicit Ping(const Options& o)
      : o_(o),
        id_(session_identity(o)),
        dds_(o.domain, "loopback", "doblab-pingpong-ping", tag(o, id_, "plant"), partition(o, id_), security(o, "plant")),
        controllers_(dds_, "controller", id_.run_id, id_.digest),
        w_(dds_, ping_topic(o), writer_qos(o)),
        r_(dds_, pong_topic(o), reader_qos(o)) {
    end_ = monotonic_ns() + seconds_ns(o.timeout);
    if (o.session) {  // as the plant: announce, and publish the progress from a thread of its own
      announcer_.emplace(dds_, qos_scenario(o), id_);
      announcer_->start_progress(std::chrono::milliseconds(o.periodic ? 2 : 20));
    }
  }

  int run() {
    const auto mt = std::chrono::milliseconds(static_cast<long>(o_.match_timeout * 1000));
    if (!w_.wait_for_match(1, mt) || !r_.wait_for_match(1, mt)) {
      std::cerr << "doblab-pingpong ping: no pong matched within " << o_.match_timeout << " s (domain " << o_.domain
                << ")\n";
      return 1;
    }
    // Both sides matched both ways: one answered exchange (resent until answered) proves it.
    if (!handshake(mt)) {
      std::cerr << "doblab-pingpong ping: pong matched but never answered within " << o_.match_timeout << " s\n";
      return 1;
    }
    json out;
    const int rc = o_.periodic ? periodic(out) : lockstep(out);
    stop_pong();
    if (announcer_) {
      announcer_->stop_progress();
      announcer_->progress(last_k_, "finished");
    }
    if (rc != 0) return rc;
    out["session"] = o_.session;
    out["foreign"] = foreign_;
    out["role"] = "ping";
    out["domain"] = o_.domain;
    out["qos"] = o_.reliable ? "reliable" : "best_effort";
    out["mode"] = o_.periodic ? "periodic" : "lockstep";
    std::cout << out.dump() << std::endl;
    return 0;
  }

 private:
  void send(std::int64_t k, std::int64_t stamp) {
    st_.k(k);
    st_.t_k(static_cast<double>(k));
    st_.q(0.5);
    st_.v(0.25);
    st_.stamp_ns(stamp);
    for (int i = 0; i < o_.instances; ++i) {
      st_.axis(static_cast<std::uint32_t>(i));
      w_.write(st_);
    }
    if (announcer_ && k >= 0 && k < 1'000'000'000'000LL) {
      last_k_ = k;
      announcer_->set_k(k);  // the plant's per-sample share of the progress: an atomic store
    }
  }

  // Takes every reply; true once the ones of every instance for k are in (`at` = when the last
  // was taken).
  bool drain(std::int64_t k, std::int64_t& at) {
    if (k != answered_k_) {
      answered_k_ = k;
      answered_.assign(static_cast<std::size_t>(o_.instances), false);
      answered_n_ = 0;
    }
    while (r_.take(cmd_, info_)) {
      if (o_.session && !controllers_.trusted(info_)) {  // the plant's check: only the session's controller
        ++foreign_;
        continue;
      }
      const std::size_t axis = cmd_.axis();
      if (cmd_.k() == k && axis < answered_.size() && !answered_[axis]) {
        answered_[axis] = true;
        if (++answered_n_ == o_.instances) at = monotonic_ns();
      } else if (cmd_.k() != k) {
        ++stray_;
      }
    }
    return answered_n_ == o_.instances;
  }

  bool timed_out() const { return g_stop || monotonic_ns() > end_; }

  bool handshake(std::chrono::milliseconds bound) {
    const std::int64_t until = monotonic_ns() + bound.count() * 1'000'000LL;
    const std::int64_t k = 1'000'000'000'000LL;
    std::int64_t at = 0;
    while (monotonic_ns() < until && !timed_out()) {
      send(k, monotonic_ns());
      const std::int64_t resend = monotonic_ns() + 50'000'000;
      while (monotonic_ns() < resend) {
        if (drain(k, at)) {
          stray_ = 0;
          return true;
        }
        r_.wait(std::chrono::nanoseconds(std::max<std::int64_t>(resend - monotonic_ns(), 0)));
      }
    }
    return false;
  }

  // Exchange k: send, wait for the reply, resend after the timeout (best-effort) or fail after
  // 2 s without an answer (reliable). Returns the round trip in ns, or −1 on failure.
  std::int64_t exchange(std::int64_t k) {
    const std::int64_t t0 = monotonic_ns();
    send(k, t0);
    const std::int64_t resend_ns = o_.reliable ? 2'000'000'000LL : static_cast<std::int64_t>(o_.resend_us * 1e3);
    std::int64_t deadline = t0 + resend_ns;
    const std::int64_t give_up = t0 + 2'000'000'000LL;
    std::int64_t at = 0;
    while (true) {
      if (drain(k, at)) return at - t0;
      const std::int64_t now = monotonic_ns();
      if (now >= give_up || timed_out()) return -1;
      if (now >= deadline) {
        ++resends_;
        send(k, t0);
        deadline = now + resend_ns;
        continue;
      }
      r_.wait(std::chrono::nanoseconds(std::min(deadline, give_up) - now));
    }
  }

  int lockstep(json& out) {
    for (long i = 0; i < o_.warmup; ++i) {
      if (exchange(i) < 0) return fail("warm-up exchange " + std::to_string(i) + " not answered");
    }
    resends_ = 0;
    stray_ = 0;
    std::vector<double> rtt_us;
    rtt_us.reserve(static_cast<std::size_t>(o_.count));
    const std::int64_t t0 = monotonic_ns();
    for (long i = 0; i < o_.count; ++i) {
      const std::int64_t rtt = exchange(o_.warmup + i);
      if (rtt < 0) return fail("exchange " + std::to_string(i) + " not answered within 2 s");
      rtt_us.push_back(static_cast<double>(rtt) / 1e3);
    }
    const double seconds = static_cast<double>(monotonic_ns() - t0) * 1e-9;
    out["exchanges"] = o_.count;
    out["seconds"] = seconds;
    out["exchanges_per_second"] = static_cast<double>(o_.count) / seconds;
    out["instances"] = o_.instances;
    out["rtt_us"] = pct_json(rtt_us);
    out["resends"] = resends_;
    out["stray_replies"] = stray_;
    return 0;
  }

  // Periodic mode, structured as doblab-plant's realtime loop: sleep to deadline j, close period
  // j-1 (its pong must have arrived before deadline j), publish ping j stamped with deadline j.
  // Pongs are stamped on arrival by the plant's command inbox (ArrivalInbox), not waited for,
  // and collected once per period as the plant does.
  int periodic(json& out) {
    const long total = o_.warmup + o_.count;
    ArrivalInbox<msg::Command> inbox;
    std::vector<ArrivalInbox<msg::Command>::Arrival> batch;
    std::vector<std::int64_t> arrived(static_cast<std::size_t>(total), -1);  // the last instance's pong per k
    std::vector<std::vector<std::int64_t>> instance_at(static_cast<std::size_t>(total),
                                                       std::vector<std::int64_t>(static_cast<std::size_t>(o_.instances), -1));
    std::vector<int> count(static_cast<std::size_t>(total), 0);
    long stray = 0;
    auto collect = [&] {
      inbox.take_all(batch);
      for (const auto& a : batch) {
        const std::int64_t k = a.sample.k();
        if (o_.session && !controllers_.trusted(a.writer)) {  // as the plant's command inbox
          ++foreign_;
        } else if (k < 0 || k >= total || a.sample.axis() >= static_cast<std::uint32_t>(o_.instances)) {
          ++stray;
        } else if (std::int64_t& at = instance_at[static_cast<std::size_t>(k)][a.sample.axis()]; at < 0) {
          at = a.at_ns;
          if (++count[static_cast<std::size_t>(k)] == o_.instances) arrived[static_cast<std::size_t>(k)] = a.at_ns;
        }
      }
    };
    r_.get()->set_listener(&inbox, eprosima::fastdds::dds::StatusMask::data_available());
    const SchedulingResult sched = setup_realtime_scheduling(o_.try_fifo, 80);
    if (!sched.warning.empty()) std::cerr << "doblab-pingpong ping: warning: " << sched.warning << "\n";
    const std::int64_t ts = seconds_ns(o_.period);
    const std::int64_t t0 = monotonic_ns() + 20'000'000;
    std::vector<std::int64_t> sent(static_cast<std::size_t>(total), 0), wake(static_cast<std::size_t>(total), 0);
    for (long j = 0; j <= total; ++j) {
      if (timed_out()) {
        r_.get()->set_listener(nullptr);
        return fail("time bound passed in period " + std::to_string(j));
      }
      const std::int64_t deadline = t0 + j * ts;
      sleep_until_ns(deadline);
      collect();
      if (j == total) break;  // period total-1 closed at this deadline
      wake[static_cast<std::size_t>(j)] = monotonic_ns();
      sent[static_cast<std::size_t>(j)] = monotonic_ns();
      send(j, deadline);
    }
    r_.get()->set_listener(nullptr);
    collect();
    std::vector<double> rtt_deadline_us, rtt_send_us, rtt_on_time_us, wake_us;
    long overruns = 0, late_wakes = 0, missed = 0, instance_misses = 0;
    for (long j = o_.warmup; j < total; ++j) {
      const auto i = static_cast<std::size_t>(j);
      const std::int64_t deadline = t0 + j * ts, next = deadline + ts;
      const std::int64_t at = arrived[i];
      const bool late = wake[i] - deadline > ts;  // as the plant's overruns
      const bool got = at >= 0 && at < next;
      wake_us.push_back(static_cast<double>(wake[i] - deadline) / 1e3);
      if (late) ++late_wakes;
      if (!got) ++missed;
      if (late || !got) ++overruns;
      for (const std::int64_t t : instance_at[i]) instance_misses += late || t < 0 || t >= next;
      if (at >= 0) {  // every pong that came back, on time or late (as doblab's command latency)
        rtt_deadline_us.push_back(static_cast<double>(at - deadline) / 1e3);
        rtt_send_us.push_back(static_cast<double>(at - sent[i]) / 1e3);
      }
      if (got) rtt_on_time_us.push_back(static_cast<double>(at - deadline) / 1e3);
    }
    out["period_s"] = o_.period;
    out["periods"] = o_.count;
    out["overruns"] = overruns;
    out["overrun_pct"] = 100.0 * static_cast<double>(overruns) / static_cast<double>(o_.count);
    out["late_wakes"] = late_wakes;
    out["instances"] = o_.instances;
    out["instance_misses"] = instance_misses;
    out["instance_miss_pct"] = 100.0 * static_cast<double>(instance_misses) / static_cast<double>(o_.count * o_.instances);
    out["missed_pongs"] = missed;
    out["rtt_us"] = pct_json(rtt_deadline_us);  // from the deadline, as doblab's command latency
    out["rtt_from_send_us"] = pct_json(rtt_send_us);
    out["rtt_on_time_us"] = pct_json(rtt_on_time_us);  // censored: only the pongs back before the next deadline
    out["wake_latency_us"] = pct_json(wake_us);
    out["stray_replies"] = stray;
    out["scheduling"] = json{{"policy", sched.policy}, {"priority", sched.priority},
                             {"memory_locked", sched.memory_locked}, {"timer_slack_ns", sched.timer_slack_ns}};
    return 0;
  }

  int fail(const std::string& why) {
    std::cerr << "doblab-pingpong ping: " << why << " (domain " << o_.domain << ")\n";
    return 1;
  }

  // Tells the pong to stop (best-effort: a few times; the pong also stops when we unmatch).
  void stop_pong() {
    for (int i = 0; i < 3; ++i) {
      send(kStopK, monotonic_ns());
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (o_.reliable) w_.wait_acknowledged(std::chrono::milliseconds(500));
  }

  const Options& o_;
  SessionIdentity id_;
  Participant dds_;
  TrustedWriters controllers_;
  StateWriter w_;
  CommandReader r_;
  std::optional<SessionAnnouncer> announcer_;
  msg::State st_;
  msg::Command cmd_;
  eprosima::fastdds::dds::SampleInfo info_;
  std::int64_t last_k_ = 0;
  long foreign_ = 0;
  std::int64_t end_ = 0;
  long resends_ = 0;
  long stray_ = 0;
  std::int64_t answered_k_ = -1;  // the exchange drain() counts the instances of
  std::vector<bool> answered_;
  int answered_n_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    if (o.role == "pong") {
      Pong p(o);
      return p.run();
    }
    Ping p(o);
    return p.run();
  } catch (const ProfileError& e) {  // bad profile or DDS Security file
    std::cerr << "doblab-pingpong " << o.role << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "doblab-pingpong " << o.role << ": error: " << e.what() << "\n";
    return 1;
  }
}
