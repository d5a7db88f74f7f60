// The plant's side of process faults (docs/design.md §8). The launcher executes them (kill, stop,
// continue, restart); in lockstep the plant holds simulated time at each step's sample: it
// publishes `fault_hold` {step, fault, action, node, k} on doblab/event and waits for the
// `fault_done` {step} of the session's launcher (a participant tagged role=launcher that joined
// the session; anyone else's is foreign). The wait ends only when the launcher says so or DDS
// says the launcher is gone — then the run cannot go on deterministically and the plant stops.
#pragma once

#include <algorithm>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/scenario/fault_timeline.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"
#include "session/session_link.hpp"

namespace doblab::transport {

class FaultHold {
 public:
  FaultHold(Participant& p, const Scenario& s, const SessionIdentity& id);

  // What the plant does while it holds: publish the `fault_hold` event of a step (`step` = its
  // index), tell whether a node's new participant(s) `fresh` subscribed to what the plant
  // publishes for it, and whether to give up (a stop signal).
  struct Hooks {
    std::function<void(const ProcessStep&, std::size_t step)> announce;
    std::function<bool(const std::string& node, const std::vector<GuidPrefix>& fresh)> subscribed;
    std::function<bool()> stop;
  };
  // Lockstep: holds simulated time at sample k while steps are due at k: each is announced, then
  // the launcher's fault_done is awaited, then (restart, resume) the node's new participant and
  // its subscriptions — a state published before that would be lost to it. False: the launcher
  // is gone, or stop().
  bool hold_at(std::int64_t k, const Hooks& h);

  bool any() const { return !steps_.empty(); }
  // The next step if it is due at sample k.
  const ProcessStep* due(std::int64_t k) const;
  // Waits for fault_done of the next step; true and advances when it came, false when the
  // launcher is gone or `stop()` says so.
  bool wait_done(const std::function<bool()>& stop);
  bool launcher_present();
  // Set once a step was executed without the node's `fault_ready` (the launcher waited in vain):
  // what the node had not yet handed on may be lost, so the run is not deterministic. Says why.
  const std::optional<std::string>& unconfirmed() const { return unconfirmed_; }

 private:
  void take_done();
  bool wait_rejoined(const std::string& node, const std::vector<GuidPrefix>& old, const Hooks& h);
  Participant& p_;
  const SessionIdentity& id_;
  std::vector<ProcessStep> steps_;
  std::size_t next_ = 0;
  EventReader event_r_;
  TrustedWriters launchers_;
  std::set<std::int64_t> done_;
  std::optional<std::string> unconfirmed_;
};

}  // namespace doblab::transport
