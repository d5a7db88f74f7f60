// ControllerEngine: the controller node's logic without DDS (docs/design.md §3). Per state sample:
//   1. content validation (axis, finite, magnitude, 0 ≤ k < samples) — before anything else;
//   2. a resend of an answered state (same k, same q and v) gets the same command again
//      (idempotent, best-effort lockstep); the same k with other values is rejected as stale;
//   3. a new state (k > last) is stepped by controller_step() — the same step as `simulate` —
//      and answered; skipped k are counted as missed.
// It also keeps the period statistics (arrival interval minus the nominal T_s, realtime only).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

#include "core/loop/controller.hpp"
#include "core/loop/controller_checkpoint.hpp"
#include "core/base/recent_window.hpp"
#include "core/runtime/ports.hpp"
#include "core/loop/sample_check.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::runtime {

struct ControllerRecord {
  std::int64_t k = 0;
  ControllerOutput out;
  std::int64_t compute_ns = 0;
  std::int64_t period_error_ns = 0;
  std::uint8_t flags = 0;
};

struct ControllerReply {
  enum Kind { answer, resend, rejected } kind = rejected;
  Rejection reason = Rejection::none;
  CommandMsg command;      // answer and resend
  ControllerRecord record;  // answer only
};

class ControllerEngine {
 public:
  // `axis`: the joint it serves (docs/design.md §12; 0 for one axis): a state of another is wrong_axis.
  ControllerEngine(const Scenario& s, EventSink& events, std::uint32_t axis = kAxis);
  std::uint32_t axis() const { return axis_; }

  // `trusted` = from the session's plant; arrival_ns = when the state arrived (or was released
  // by the delay line); now() is read around the step for the compute time.
  template <class Now>
  ControllerReply on_state(const StateMsg& st, bool trusted, std::int64_t arrival_ns, Now now);

  std::int64_t last_k() const { return last_k_; }
  // Warm restart (docs/design.md §8): the memory after the last answered state, and back.
  ControllerCheckpoint checkpoint() const { return {last_k_, cs_}; }
  void restore(const ControllerCheckpoint& c) {
    cs_ = c.state;
    last_k_ = c.k;
  }
  nlohmann::json end_record() const;
  void count_lost_by_model() { ++lost_by_model_; }
  void count_received() { ++received_; }

 private:
  struct Answered {
    double q = 0.0, v = 0.0;
    CommandMsg command;
  };
  void reject(Rejection r, std::int64_t k);
  void account_period(ControllerRecord& rec, std::int64_t k, std::int64_t arrival_ns);

  const Scenario& s_;
  EventSink& events_;
  ControllerConfig cc_;
  ControllerState cs_;
  std::int64_t ts_ns_;
  std::int64_t horizon_;
  std::uint32_t axis_;
  RecentWindow<Answered> recent_;
  std::int64_t last_k_ = -1;
  std::int64_t last_arrival_ = 0;
  std::int64_t steps_ = 0, missed_ = 0, resends_ = 0, overruns_ = 0, lost_by_model_ = 0, received_ = 0;
  double jitter_sum_sq_ = 0.0;
  std::int64_t jitter_max_ = 0, jitter_n_ = 0;
  RejectionCounts rejected_;
};

template <class Now>
ControllerReply ControllerEngine::on_state(const StateMsg& st, bool trusted, std::int64_t arrival_ns, Now now) {
  ControllerReply r;
  if (!trusted) {
    reject(r.reason = Rejection::foreign, st.k);
    return r;
  }
  if ((r.reason = check_state_content(st.axis, axis_, st.k, st.q, st.v, horizon_)) != Rejection::none) {
    reject(r.reason, st.k);
    return r;
  }
  if (st.k <= last_k_) {
    const Answered* a = recent_.find(st.k);
    if (a && a->q == st.q && a->v == st.v) {
      ++resends_;
      r.kind = ControllerReply::resend;
      r.command = a->command;
      return r;
    }
    reject(r.reason = Rejection::stale, st.k);
    return r;
  }
  ControllerRecord& rec = r.record;
  rec.k = st.k;
  if (last_k_ >= 0 && st.k > last_k_ + 1) {
    missed_ += st.k - last_k_ - 1;
    rec.flags |= kFlagMissed;
  }
  const std::int64_t t0 = now();
  rec.out = controller_step(cc_, cs_, st.k, st.q, st.v);
  r.command = CommandMsg{axis_, st.k, rec.out.current, st.stamp_ns, now()};
  rec.compute_ns = r.command.stamp_ns - t0;
  if (rec.compute_ns > ts_ns_) {
    ++overruns_;
    rec.flags |= kFlagOverrun;
  }
  recent_.put(st.k, Answered{st.q, st.v, r.command});
  account_period(rec, st.k, arrival_ns);
  last_k_ = st.k;
  ++steps_;
  r.kind = ControllerReply::answer;
  return r;
}

}  // namespace doblab::runtime
