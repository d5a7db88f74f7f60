#include "core/scenario/chaos_timeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace doblab {

const char* const kChaosBaseScenario =
    "# The built-in base of `doblab check --chaos` (core/scenario/chaos_timeline.hpp): Fig. 6-like\n"
    "# regulation at T_s = 1 ms for 0.4 s with a load step; each timeline adds `faults:`.\n"
    "name: chaos\n"
    "mode: lockstep\n"
    "duration: 0.4\n"
    "sample_time: 1.0e-3\n"
    "plant: {inertia: 0.003, torque_constant: 0.25, watchdog_samples: 20,\n"
    "        disturbance: {load_steps: [{time: 0.05, torque: 0.2}]}}\n"
    "controller: {nominal_inertia: 0.003, nominal_torque_constant: 0.25, dob: {bandwidth: 100},\n"
    "             pd: {kp: 100, kd: 20}}\n";

namespace {

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Draws from mt19937_64 by plain arithmetic (the standard distributions differ between
// libraries; the timelines must not).
class Draw {
 public:
  Draw(std::uint64_t seed, std::uint64_t index) : rng_(splitmix(splitmix(seed) ^ index)) {}
  double unit() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  bool chance(double p) { return unit() < p; }
  // A whole number in [lo, hi] (lo when hi < lo).
  std::int64_t between(std::int64_t lo, std::int64_t hi) {
    if (hi <= lo) return lo;
    return std::min(hi, lo + static_cast<std::int64_t>(unit() * static_cast<double>(hi - lo + 1)));
  }
  template <class T>
  const T& pick(const std::vector<T>& v) {
    return v[static_cast<std::size_t>(between(0, static_cast<std::int64_t>(v.size()) - 1))];
  }
  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

// The shortest text that reads back as v.
std::string num(double v) {
  char buf[32];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

struct Window {
  std::string kind, path;
  std::int64_t from, to;
};

bool clashes(const Window& a, const Window& b) {
  if (a.kind != b.kind || a.to <= b.from || b.to <= a.from) return false;
  if (a.kind != "delay" && a.kind != "loss") return true;
  return a.path == "both" || b.path == "both" || a.path == b.path;
}

class Builder {
 public:
  Builder(const Scenario& s, Draw& d)
      : s_(s), d_(d), n_(s.samples()), lo_(std::max<std::int64_t>(1, n_ / 20)), hi_(n_ * 19 / 20) {}

  void windows();
  void instants();
  void controller(bool standby);
  void monitor();
  ChaosTimeline finish(bool standby);

 private:
  // The shortest time the loader maps back to sample k (k = round(t/T_s)).
  std::string at(std::int64_t k) const {
    char buf[32];
    for (int precision = 1; precision <= 17; ++precision) {
      std::snprintf(buf, sizeof buf, "%.*g", precision, static_cast<double>(k) * s_.sample_time);
      if (std::llround(std::strtod(buf, nullptr) / s_.sample_time) == k) break;
    }
    return buf;
  }
  void add(const std::string& kind, const std::string& body) {
    items_.push_back("{kind: " + kind + body + "}");
    kinds_.push_back(kind);
  }
  void window(const std::string& kind, std::int64_t from, std::int64_t to, const std::string& body) {
    add(kind, ", from: " + at(from) + ", to: " + at(to) + body);
  }
  void instant(const std::string& kind, std::int64_t k, const std::string& body) { add(kind, ", at: " + at(k) + body); }
  std::string window_body(const std::string& kind, const std::string& path);

  const Scenario& s_;
  Draw& d_;
  std::int64_t n_, lo_, hi_;
  std::vector<Window> placed_;
  std::vector<std::int64_t> crashes_;  // the controller's crash samples
  std::vector<std::string> items_, kinds_;
};

std::string Builder::window_body(const std::string& kind, const std::string& path) {
  // One draw per statement: the order of operands of + is unspecified, the timeline must not be.
  if (kind == "delay") {
    const std::string samples = std::to_string(d_.between(0, 30));
    const std::string fraction = d_.pick(std::vector<std::string>{"0", "0.25", "0.5", "0.75"});
    std::string b = ", path: " + path + ", samples: " + samples + ", fraction: " + fraction;
    if (d_.chance(0.3)) {
      const std::string distribution = d_.pick(std::vector<std::string>{"uniform", "normal", "exponential"});
      const std::string scale = d_.pick(std::vector<std::string>{"0.5", "1", "3"});
      b += ", jitter: {distribution: " + distribution + ", scale: " + scale + "}";
    }
    return b;
  }
  if (kind == "loss") return ", path: " + path + ", rate: " + d_.pick(std::vector<std::string>{"0.2", "0.5", "1"});
  if (kind == "sensor_bias") return d_.chance(0.5) ? ", position: 0.01" : ", velocity: -0.5";
  if (kind == "sensor_noise") return d_.chance(0.5) ? ", position_std: 0.001" : ", velocity_std: 0.2";
  if (kind == "load_pulse") return ", torque: " + d_.pick(std::vector<std::string>{"0.3", "-0.2"});
  return "";  // sensor_freeze
}

void Builder::windows() {
  const std::vector<std::string> kinds{"delay", "loss", "sensor_freeze", "sensor_bias", "sensor_noise", "load_pulse"};
  const std::int64_t count = d_.between(0, 6);
  for (std::int64_t i = 0; i < count; ++i) {
    const std::string kind = d_.pick(kinds);
    const std::string path =
        kind == "delay" || kind == "loss" ? d_.pick(std::vector<std::string>{"state", "command", "both"}) : "";
    for (int attempt = 0; attempt < 10; ++attempt) {
      const std::int64_t from = d_.between(lo_, hi_ - 2);
      const Window w{kind, path, from, std::min(hi_, from + d_.between(1, 80))};
      if (std::any_of(placed_.begin(), placed_.end(), [&](const Window& p) { return clashes(p, w); })) continue;
      placed_.push_back(w);
      window(kind, w.from, w.to, window_body(kind, path));
      break;
    }
  }
}

void Builder::instants() {
  const std::int64_t count = d_.between(0, 2);
  for (std::int64_t i = 0; i < count; ++i) {
    const std::int64_t k = d_.between(lo_, hi_);
    switch (d_.between(0, 2)) {
      case 0: instant("inertia_change", k, ", inertia: " + num(s_.plant.inertia * d_.pick(std::vector<double>{0.5, 0.8, 1.5, 2.0}))); break;
      case 1: instant("torque_constant_change", k, ", torque_constant: " + num(s_.plant.torque_constant * d_.pick(std::vector<double>{0.8, 1.25}))); break;
      default: instant("current_limit_change", k, ", current_limit: " + d_.pick(std::vector<std::string>{"2", "20", "null"})); break;
    }
  }
}

// One of: none, a freeze, a crash and restart, a freeze then a crash and restart, a crash for
// good; the standby's primary may only crash.
void Builder::controller(bool standby) {
  const std::int64_t pattern = standby ? d_.pick(std::vector<std::int64_t>{0, 4}) : d_.between(0, 4);
  std::int64_t k = d_.between(lo_, std::max(lo_, hi_ - 150));
  auto memory = [&] { return std::string(", memory: ") + (d_.chance(0.5) ? "warm" : "cold"); };
  if (pattern == 1 || pattern == 3) {
    const std::int64_t to = k + d_.between(1, 60);
    window("controller_freeze", k, to, "");
    k = to + d_.between(1, 20);
  }
  if (pattern >= 2) crashes_.push_back(k);
  if (pattern == 2 || pattern == 3) {
    instant("controller_crash", k, "");
    const std::int64_t back = std::min(hi_, k + d_.between(1, 60));
    instant("controller_restart", back, memory());
  }
  if (pattern == 4) instant("controller_crash", k, "");
}

// A crash and restart, with no controller crash while the monitor is down (the loader refuses
// one: a crashed controller's record history dies with it, and no monitor was there to take it).
// A controller crash before the monitor's is in the property: the monitor writes what it holds of
// the dead controller before it is killed (docs/faults.md).
void Builder::monitor() {
  if (!d_.chance(0.3)) return;
  for (int attempt = 0; attempt < 10; ++attempt) {
    const std::int64_t k = d_.between(lo_, std::max(lo_, hi_ - 100)), back = k + d_.between(1, 100);
    if (std::any_of(crashes_.begin(), crashes_.end(), [&](std::int64_t c) { return c >= k && c <= back; })) continue;
    instant("monitor_crash", k, "");
    instant("monitor_restart", back, "");
    return;
  }
}

ChaosTimeline Builder::finish(bool standby) {
  std::vector<std::size_t> order(items_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  for (std::size_t i = order.size(); i > 1; --i) {
    std::swap(order[i - 1], order[static_cast<std::size_t>(d_.between(0, static_cast<std::int64_t>(i) - 1))]);
  }
  ChaosTimeline t;
  t.standby = standby;
  t.faults = "[";
  for (std::size_t i = 0; i < order.size(); ++i) {
    t.faults += (i ? ", " : "") + items_[order[i]];
    t.kinds.push_back(kinds_[order[i]]);
  }
  t.faults += "]";
  return t;
}

}  // namespace

std::vector<std::string> ChaosTimeline::overrides() const {
  return {"faults=" + faults, std::string("controller.standby=") + (standby ? "true" : "false")};
}

ChaosTimeline chaos_timeline(const Scenario& base, std::uint64_t seed, std::uint64_t index) {
  Draw d(seed, index);
  Builder b(base, d);
  const bool standby = d.chance(0.2);
  b.windows();
  b.instants();
  b.controller(standby);
  b.monitor();
  return b.finish(standby);
}

}  // namespace doblab
