#include "core/scenario/fault_timeline.hpp"

#include <algorithm>

namespace doblab {

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::delay: return "delay";
    case FaultKind::loss: return "loss";
    case FaultKind::sensor_freeze: return "sensor_freeze";
    case FaultKind::sensor_bias: return "sensor_bias";
    case FaultKind::sensor_noise: return "sensor_noise";
    case FaultKind::load_pulse: return "load_pulse";
    case FaultKind::inertia_change: return "inertia_change";
    case FaultKind::torque_constant_change: return "torque_constant_change";
    case FaultKind::current_limit_change: return "current_limit_change";
    case FaultKind::controller_freeze: return "controller_freeze";
    case FaultKind::controller_crash: return "controller_crash";
    case FaultKind::controller_restart: return "controller_restart";
    case FaultKind::monitor_crash: return "monitor_crash";
    case FaultKind::monitor_restart: return "monitor_restart";
    case FaultKind::payload_change: return "payload_change";
  }
  return "?";
}

const char* to_string(FaultPath p) {
  switch (p) {
    case FaultPath::state: return "state";
    case FaultPath::command: return "command";
    case FaultPath::both: return "both";
  }
  return "?";
}

const char* to_string(RestartMemory m) { return m == RestartMemory::warm ? "warm" : "cold"; }

const char* to_string(ProcessAction a) {
  switch (a) {
    case ProcessAction::stop: return "stop";
    case ProcessAction::resume: return "resume";
    case ProcessAction::kill: return "kill";
    case ProcessAction::restart_cold: return "restart_cold";
    case ProcessAction::restart_warm: return "restart_warm";
  }
  return "?";
}

bool is_window(FaultKind k) {
  switch (k) {
    case FaultKind::delay:
    case FaultKind::loss:
    case FaultKind::sensor_freeze:
    case FaultKind::sensor_bias:
    case FaultKind::sensor_noise:
    case FaultKind::load_pulse:
    case FaultKind::controller_freeze:
      return true;
    default:
      return false;
  }
}

bool is_process_fault(FaultKind k) {
  switch (k) {
    case FaultKind::controller_freeze:
    case FaultKind::controller_crash:
    case FaultKind::controller_restart:
    case FaultKind::monitor_crash:
    case FaultKind::monitor_restart:
      return true;
    default:
      return false;
  }
}

std::vector<ProcessStep> FaultTimeline::process_steps() const {
  std::vector<ProcessStep> out;
  for (const Fault& f : faults) {
    switch (f.kind) {
      case FaultKind::controller_freeze:
        out.push_back({f.k_from, f.index, "controller", ProcessAction::stop});
        out.push_back({f.k_to, f.index, "controller", ProcessAction::resume});
        break;
      case FaultKind::controller_crash:
        out.push_back({f.k_from, f.index, "controller", ProcessAction::kill});
        break;
      case FaultKind::controller_restart:
        out.push_back({f.k_from, f.index, "controller",
                       f.memory == RestartMemory::warm ? ProcessAction::restart_warm : ProcessAction::restart_cold});
        break;
      case FaultKind::monitor_crash:
        out.push_back({f.k_from, f.index, "monitor", ProcessAction::kill});
        break;
      case FaultKind::monitor_restart:
        out.push_back({f.k_from, f.index, "monitor", ProcessAction::restart_cold});
        break;
      default:
        break;
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const ProcessStep& a, const ProcessStep& b) { return a.k < b.k; });
  return out;
}

bool FaultTimeline::has_process_faults() const {
  return std::any_of(faults.begin(), faults.end(), [](const Fault& f) { return is_process_fault(f.kind); });
}

bool FaultTimeline::has_warm_restart() const {
  return std::any_of(faults.begin(), faults.end(), [](const Fault& f) {
    return f.kind == FaultKind::controller_restart && f.memory == RestartMemory::warm;
  });
}

namespace {
// Up at k: the last crash/restart at or before k decides; a freeze window covering k makes it down.
bool node_up(const std::vector<Fault>& faults, std::int64_t k, FaultKind crash, FaultKind restart,
             std::optional<FaultKind> freeze) {
  bool up = true;
  std::int64_t last = -1;
  for (const Fault& f : faults) {
    if ((f.kind == crash || f.kind == restart) && f.k_from <= k && f.k_from >= last) {
      last = f.k_from;
      up = f.kind == restart;
    }
    if (freeze && f.kind == *freeze && f.active_at(k)) return false;
  }
  return up;
}
}  // namespace

bool FaultTimeline::controller_up(std::int64_t k) const {
  return node_up(faults, k, FaultKind::controller_crash, FaultKind::controller_restart, FaultKind::controller_freeze);
}

bool FaultTimeline::monitor_up(std::int64_t k) const {
  return node_up(faults, k, FaultKind::monitor_crash, FaultKind::monitor_restart, std::nullopt);
}

bool FaultTimeline::controller_up_at_monitor_restart(std::int64_t k) const {
  std::int64_t at = -1;
  for (const Fault& f : faults) {
    if (f.kind == FaultKind::monitor_restart && f.k_from >= k && (at < 0 || f.k_from < at)) at = f.k_from;
  }
  return controller_up(at < 0 ? k : at);
}

// controller_up(k) changes only where a controller fault starts or ends (node_up depends on the
// crashes/restarts at or before k and the freezes covering k): between two such boundaries it is
// constant, so the down intervals are the boundary segments where it is false, merged.
std::vector<std::pair<std::int64_t, std::int64_t>> FaultTimeline::controller_down(std::int64_t samples) const {
  std::vector<std::int64_t> at{0};
  for (const Fault& f : faults) {
    if (f.kind == FaultKind::controller_freeze || f.kind == FaultKind::controller_crash ||
        f.kind == FaultKind::controller_restart) {
      at.push_back(f.k_from);
      at.push_back(f.k_to);
    }
  }
  std::sort(at.begin(), at.end());
  at.erase(std::unique(at.begin(), at.end()), at.end());
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  for (std::size_t i = 0; i < at.size() && at[i] < samples; ++i) {
    const std::int64_t a = at[i], b = i + 1 < at.size() ? std::min(at[i + 1], samples) : samples;
    if (a < 0 || controller_up(a)) continue;
    if (!out.empty() && out.back().second == a) {
      out.back().second = b;
    } else {
      out.emplace_back(a, b);
    }
  }
  return out;
}

}  // namespace doblab
