// Readiness before the first sample (docs/design.md §3), one rule for the three nodes: a node
// starts its loop only when the conditions of its role hold (its session's peers joined, their
// endpoints matched with its own). The plant, which owns the session, needs them all at once:
// they are checked, in order, every `poll_ns`, until they all hold at one check, the timeout
// passes or a stop is requested. A joining controller or monitor awaits them in order, each
// within the timeout, and does not check one again once it held (a peer's match that flaps
// while a fault restarts it does not hold the others up). The node that does not become ready
// names the first condition that did not hold, and exits 3.
//   plant:       launcher (with process faults), controller(s), monitor, their endpoints
//   controller:  the plant's state writer, command reader and events; the monitor's reader
//   monitor:     the plant's telemetry and events, the controller's status (when expected)
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/runtime/ports.hpp"

namespace doblab::runtime {

struct ReadinessCondition {
  std::string unmet;  // what is missing, e.g. "no doblab-controller joined the session"
  std::function<bool()> holds;
};

// nullopt when every condition holds; else the `unmet` of the first that did not. `refresh` runs
// before each check (e.g. to list the session's members once for all conditions).
std::optional<std::string> await_readiness(const std::vector<ReadinessCondition>& conditions, std::int64_t timeout_ns,
                                           Clock& clock, const std::function<void()>& refresh = {},
                                           std::int64_t poll_ns = 5'000'000);
// The joining peers' rule: each condition in turn, each within `timeout_ns`.
std::optional<std::string> await_readiness_in_order(const std::vector<ReadinessCondition>& conditions,
                                                    std::int64_t timeout_ns, Clock& clock,
                                                    std::int64_t poll_ns = 5'000'000);

}  // namespace doblab::runtime
