// The launcher's view of a run over DDS (docs/design.md §1: no side channel a remote host would not
// have): the session's progress k from doblab/progress (session partition; other sessions are
// noticed on doblab/session) and the nodes' end records from
// doblab/event (transient-local, so records published before it looked are still there).
// Process faults (docs/design.md §8): the plant's `fault_hold` {step} events say which step it holds
// for (lockstep); the launcher answers with `fault_done` {step} on doblab/event once executed.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <memory>
#include <set>

#include "core/loop/controller_checkpoint.hpp"

#include "transport/qos.hpp"
#include "transport/records.hpp"
#include "session/session_link.hpp"

namespace doblab::transport {

class LauncherLink {
 public:
  LauncherLink(const Scenario& s, const SessionIdentity& id);
  // Takes what arrived; returns the newest progress k of our session (−1 before the start).
  std::int64_t poll();
  const nlohmann::json& plant_end() const { return plant_end_; }
  const nlohmann::json& controller_end() const { return controller_end_; }
  // By joint (a robot's nodes send one end record per joint; one axis: joint 0's only).
  const std::map<std::uint32_t, nlohmann::json>& plant_ends() const { return plant_ends_; }
  const std::map<std::uint32_t, nlohmann::json>& controller_ends() const { return controller_ends_; }
  // Steps of FaultTimeline::process_steps() the plant holds for (lockstep).
  bool held(std::size_t step) const { return holds_.count(step) > 0; }
  // The node of a step handed its records on before it (`fault_ready`): the controller published
  // them before a stop/kill, the monitor wrote them before a kill (session/monitor_handoff.hpp).
  bool ready(std::size_t step) const { return ready_.count(step) > 0; }
  void done(std::size_t step, std::int64_t k, const nlohmann::json& detail);
  // The newest checkpoint of the session's controller (warm restart), if any came.
  const std::optional<ControllerCheckpoint>& checkpoint() const { return checkpoint_; }
  // Participants of the session with this role (alive ones; `all`: also those gone).
  std::vector<GuidPrefix> members(const std::string& role, bool all = false);

 private:
  SessionIdentity id_;
  int domain_;
  std::set<std::uint64_t> others_;  // other live sessions seen on the domain (warned once)
  Participant dds_;
  SessionReader session_r_;
  ProgressReader progress_r_;
  EventReader event_r_;
  EventWriter event_w_;
  std::unique_ptr<CheckpointReader> checkpoint_r_;
  std::optional<ControllerCheckpoint> checkpoint_;
  TrustedWriters plants_;
  TrustedWriters controllers_;
  TrustedWriters monitors_;
  std::int64_t k_ = -1;
  nlohmann::json plant_end_;
  nlohmann::json controller_end_;
  std::map<std::uint32_t, nlohmann::json> plant_ends_, controller_ends_;
  std::set<std::size_t> holds_;
  std::set<std::size_t> ready_;
};

}  // namespace doblab::transport
