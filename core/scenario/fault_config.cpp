#include "core/scenario/fault_config.hpp"

#include <algorithm>
#include <cmath>

namespace doblab {
namespace {

using config::MapReader;
using config::Options;

const Options<FaultKind> kKinds{{"delay", FaultKind::delay},
                                {"loss", FaultKind::loss},
                                {"sensor_freeze", FaultKind::sensor_freeze},
                                {"sensor_bias", FaultKind::sensor_bias},
                                {"sensor_noise", FaultKind::sensor_noise},
                                {"load_pulse", FaultKind::load_pulse},
                                {"inertia_change", FaultKind::inertia_change},
                                {"torque_constant_change", FaultKind::torque_constant_change},
                                {"current_limit_change", FaultKind::current_limit_change},
                                {"controller_freeze", FaultKind::controller_freeze},
                                {"controller_crash", FaultKind::controller_crash},
                                {"controller_restart", FaultKind::controller_restart},
                                {"monitor_crash", FaultKind::monitor_crash},
                                {"monitor_restart", FaultKind::monitor_restart},
                                {"payload_change", FaultKind::payload_change}};
const Options<FaultPath> kPaths{{"state", FaultPath::state}, {"command", FaultPath::command}, {"both", FaultPath::both}};
const Options<RestartMemory> kMemory{{"cold", RestartMemory::cold}, {"warm", RestartMemory::warm}};
using config::kPhysMax;
using config::kPhysMin;
using config::kTimeMax;
using config::sample_of;
constexpr double kBig = 1e9;
constexpr std::size_t kMaxFaults = 1000;

void read_times(MapReader& m, Fault& f, const Scenario& s) {
  const std::int64_t n = s.samples();
  const std::string end = "the run has " + std::to_string(n) + " samples (duration " + config::fmt(s.duration) + " s)";
  if (is_window(f.kind)) {
    f.from = m.number("from", std::nullopt, 0.0, kTimeMax);
    f.to = m.number("to", std::nullopt, 0.0, kTimeMax);
    f.k_from = sample_of(f.from, s.sample_time);
    f.k_to = sample_of(f.to, s.sample_time);
    if (f.k_from >= n) m.fail("from", "a time before the end of the run", end);
    if (f.k_to <= f.k_from) {
      m.fail("to", "a time at least one sample_time after from (" + config::fmt(f.from) + " s)",
             "faults act on whole samples, k = round(t/T_s)");
    }
  } else {
    f.from = f.to = m.number("at", std::nullopt, 0.0, kTimeMax);
    f.k_from = f.k_to = sample_of(f.from, s.sample_time);
    if (f.k_from >= n) m.fail("at", "a time before the end of the run", end);
  }
}

void read_kind_fields(MapReader& m, Fault& f) {
  switch (f.kind) {
    case FaultKind::delay: {
      f.path = m.choice<FaultPath>("path", std::nullopt, kPaths);
      config::read_delay_fields(m, f.delay);
      break;
    }
    case FaultKind::loss:
      f.path = m.choice<FaultPath>("path", std::nullopt, kPaths);
      f.rate = m.number("rate", std::nullopt, 0.0, 1.0, true, false, "1 = partition");
      break;
    case FaultKind::sensor_bias:
      f.position = m.number("position", 0.0, -kBig, kBig);
      f.velocity = m.number("velocity", 0.0, -kBig, kBig);
      if (f.position == 0.0 && f.velocity == 0.0) {
        // neither written: a mistyped key (positon) is named rather than reported as missing
        if (!m.has("position") && !m.has("velocity")) m.missing("position", "a non-zero position or velocity bias");
        m.fail("position", "a non-zero position or velocity bias");
      }
      break;
    case FaultKind::sensor_noise:
      f.position_std = m.number("position_std", 0.0, 0.0, kBig);
      f.velocity_std = m.number("velocity_std", 0.0, 0.0, kBig);
      if (f.position_std == 0.0 && f.velocity_std == 0.0) {
        if (!m.has("position_std") && !m.has("velocity_std")) m.missing("velocity_std", "a position_std or velocity_std > 0");
        m.fail("velocity_std", "a position_std or velocity_std > 0");
      }
      break;
    case FaultKind::load_pulse:
      f.torque = m.number("torque", std::nullopt, -kBig, kBig);
      break;
    case FaultKind::inertia_change:
      f.value = m.number("inertia", std::nullopt, kPhysMin, kPhysMax);
      break;
    case FaultKind::torque_constant_change:
      f.value = m.number("torque_constant", std::nullopt, kPhysMin, kPhysMax);
      break;
    case FaultKind::current_limit_change:
      if (!m.has("current_limit")) m.missing("current_limit", "a number > 0, or null for no limit");
      f.value = m.optional_number("current_limit", 0.0, kBig, true, false);
      break;
    case FaultKind::controller_restart:
      f.memory = m.choice("memory", std::optional(RestartMemory::cold), kMemory);
      break;
    case FaultKind::payload_change:
      f.value = m.number("mass", std::nullopt, 0.0, kPhysMax);
      break;
    default:
      break;
  }
}

bool paths_meet(FaultPath a, FaultPath b) { return a == FaultPath::both || b == FaultPath::both || a == b; }

std::string item_path(std::size_t i) { return "faults[" + std::to_string(i) + "]"; }

// Two windows of one kind (and path) may not overlap: which one applies would be a guess.
void check_overlaps(const std::vector<Fault>& faults, const std::vector<MapReader>& readers) {
  for (std::size_t i = 0; i < faults.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const Fault& a = faults[j];
      const Fault& b = faults[i];
      if (a.kind != b.kind || !is_window(a.kind) || a.axis != b.axis) continue;  // another joint's: no conflict
      if ((a.kind == FaultKind::delay || a.kind == FaultKind::loss) && !paths_meet(a.path, b.path)) continue;
      if (b.k_from < a.k_to && a.k_from < b.k_to) {
        readers[i].fail("from", "a window that does not overlap " + item_path(j) + " (" + to_string(a.kind) + " " +
                                    config::fmt(a.from) + "–" + config::fmt(a.to) + " s)");
      }
    }
  }
}

// The faults before `f` in time (file order at equal k), sorted so: the state of a node is
// walked in time, whatever order the file lists its faults in.
FaultTimeline faults_before(const std::vector<Fault>& faults, const Fault& f) {
  auto before = [](const Fault& a, const Fault& b) { return a.k_from != b.k_from ? a.k_from < b.k_from : a.index < b.index; };
  FaultTimeline earlier;
  for (const Fault& g : faults) {
    if (g.index != f.index && before(g, f)) earlier.faults.push_back(g);
  }
  std::sort(earlier.faults.begin(), earlier.faults.end(), before);
  return earlier;
}

// Crash only when up, restart only when down, a freeze only while up; with a hot standby the
// primary may crash (the standby takes over) but not freeze or restart (it would take ownership
// back with memory that differs from the standby's).
void check_process_order(const Scenario& s, const std::vector<MapReader>& readers) {
  const std::vector<Fault>& faults = s.faults.faults;
  for (const Fault& f : faults) {
    const MapReader& m = readers[f.index];
    const char* key = is_window(f.kind) ? "from" : "at";
    const FaultTimeline earlier = faults_before(faults, f);
    switch (f.kind) {
      case FaultKind::controller_crash:
      case FaultKind::monitor_crash: {
        const bool up = f.kind == FaultKind::controller_crash ? earlier.controller_up(f.k_from) : earlier.monitor_up(f.k_from);
        if (!up) m.fail(key, std::string("a time when the ") + (f.kind == FaultKind::controller_crash ? "controller" : "monitor") +
                                 " is running (it is already down or frozen then)");
        if (f.kind == FaultKind::controller_crash && !earlier.monitor_up(f.k_from)) {
          for (const Fault& g : faults) {
            if (g.kind == FaultKind::monitor_restart && g.k_from >= f.k_from) {
              m.fail(key, "a time when the monitor is running (it is down until " + item_path(g.index) + " at " +
                              config::fmt(g.from) + " s)",
                     "the restarted monitor fetches what it missed from the writers' history, and a crashed "
                     "controller's history dies with it");
            }
          }
        }
        break;
      }
      case FaultKind::controller_restart:
      case FaultKind::monitor_restart: {
        const bool ctl = f.kind == FaultKind::controller_restart;
        bool down = false;  // a crash of this node before it and no restart in between
        for (const Fault& g : earlier.faults) {
          if (g.kind == (ctl ? FaultKind::controller_crash : FaultKind::monitor_crash)) down = true;
          if (g.kind == f.kind) down = false;
        }
        if (!down) {
          m.fail(key, std::string("a time after a ") + (ctl ? "controller_crash" : "monitor_crash") + " (the " +
                          (ctl ? "controller" : "monitor") + " is running then)");
        }
        if (ctl && s.controller.standby) {
          m.fail("kind", "no controller_restart with controller.standby: true",
                 "after a failover the standby owns doblab/command; a restarted primary would take it back with other memory");
        }
        break;
      }
      case FaultKind::controller_freeze: {
        if (s.controller.standby) {
          m.fail("kind", "no controller_freeze with controller.standby: true",
                 "a resumed primary would take ownership back with memory that differs from the standby's");
        }
        for (const Fault& g : faults) {
          const bool crash_like = g.kind == FaultKind::controller_crash || g.kind == FaultKind::controller_restart;
          if (crash_like && g.k_from >= f.k_from && g.k_from <= f.k_to) {
            m.fail("to", "a window without a controller crash or restart inside it (" + item_path(g.index) + " at " +
                             config::fmt(g.from) + " s)");
          }
        }
        std::vector<Fault> before;
        for (const Fault& g : faults) {
          if (g.k_from < f.k_from && g.kind != FaultKind::controller_freeze) before.push_back(g);
        }
        if (!FaultTimeline{before}.controller_up(f.k_from)) {
          m.fail("from", "a time when the controller is running (it is crashed then)");
        }
        break;
      }
      default:
        break;
    }
  }
}

}  // namespace

void read_faults(MapReader& top, Scenario& s) {
  s.faults.faults.clear();
  if (!top.has_non_null("faults")) return;
  YAML::Node list = top.raw("faults");
  if (!list.IsSequence()) top.fail("faults", "a list of faults ({kind, from, to, ...} or {kind, at, ...})");
  if (list.size() > kMaxFaults) top.fail("faults", "a list of at most " + std::to_string(kMaxFaults) + " faults");
  std::vector<MapReader> readers;
  readers.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = item_path(i);
    if (!list[i].IsMap()) {
      throw ConfigError(top.source().where(item, list[i]) + ": " + item + ": expected a mapping {kind, ...}, got " +
                        config::show(list[i]));
    }
    readers.emplace_back(list[i], item, top.source());
    MapReader& m = readers.back();
    Fault f;
    f.index = i;
    f.kind = m.choice<FaultKind>("kind", std::nullopt, kKinds);
    read_times(m, f, s);
    read_kind_fields(m, f);
    if (m.has("axis")) f.axis = static_cast<std::size_t>(m.integer("axis", 0, 0, static_cast<std::int64_t>(kMaxAxes) - 1));
    m.finish();
    s.faults.faults.push_back(f);
  }
  check_overlaps(s.faults.faults, readers);
  check_process_order(s, readers);
}

}  // namespace doblab
