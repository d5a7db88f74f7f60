// The launcher's view of a run over DDS (DESIGN.md §1: no side channel a remote host would not
// have): the session's progress k from doblab/session and the nodes' end records from
// doblab/event (transient-local, so records published before it looked are still there).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "transport/qos.hpp"
#include "transport/records.hpp"
#include "transport/session_link.hpp"

namespace doblab::transport {

class LauncherLink {
 public:
  LauncherLink(const Scenario& s, const SessionIdentity& id);
  // Takes what arrived; returns the newest progress k of our session (−1 before the start).
  std::int64_t poll();
  const nlohmann::json& plant_end() const { return plant_end_; }
  const nlohmann::json& controller_end() const { return controller_end_; }

 private:
  SessionIdentity id_;
  int domain_;
  std::set<std::uint64_t> others_;  // other live sessions seen on the domain (warned once)
  Participant dds_;
  SessionReader session_r_;
  EventReader event_r_;
  TrustedWriters plants_;
  TrustedWriters controllers_;
  std::int64_t k_ = -1;
  nlohmann::json plant_end_;
  nlohmann::json controller_end_;
};

}  // namespace doblab::transport
