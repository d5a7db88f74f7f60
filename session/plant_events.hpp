// The controller's side of the plant's events (docs/design.md §3, §8), trusted only from the
// session's plant (anything else is counted as foreign): the end of the run, and in lockstep a
// `fault_hold` for a step that will stop or kill this controller — then `before_fault` sends
// what is still unpublished (status records, the checkpoint) and `fault_ready` {step, action}
// tells the launcher that it may act.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

#include "transport/records.hpp"
#include "session/session_link.hpp"

namespace doblab::transport {

class PlantEvents {
 public:
  PlantEvents(Participant& p, const Scenario& s, const SessionIdentity& id, EventWriter& ours);
  // Takes what arrived; true once the plant's `end` came.
  bool poll(const std::function<void()>& before_fault);
  bool wait(std::chrono::milliseconds timeout) { return reader_.wait(timeout); }
  // Our own event writer matches our reader too: 2 = ours + the plant's.
  bool plant_present() const { return reader_.matched() >= 2; }
  std::int64_t foreign() const { return foreign_; }

 private:
  EventReader reader_;
  TrustedWriters plants_;
  EventWriter& ours_;
  std::int64_t foreign_ = 0;
  bool ended_ = false;
};

}  // namespace doblab::transport
