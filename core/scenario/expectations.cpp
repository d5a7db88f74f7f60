#include "core/scenario/expectations.hpp"

#include <cmath>

#include "core/scenario/expectation_config.hpp"

namespace doblab {

const std::vector<std::string> kKnownEventKinds{
    "fault_start", "fault_end",      "fault",      "watchdog_trip", "watchdog_recover", "peer_lost",
    "peer_back",   "takeover",       "rejected",   "fault_hold",    "fault_ready",      "fault_done",
    "fault_executed", "fault_injected", "mode",   "end",           "error"};

std::size_t Expectations::count() const {
  std::size_t n = figures.size() + windows.size() + events.size();
  for (bool b : {stable.has_value(), diverged.has_value(), complete.has_value(), classification.has_value(),
                 predicted.stable.has_value(), predicted.has_unstable_from, predicted.segments.has_value(),
                 predicted.workspace_stable.has_value()}) {
    n += b ? 1 : 0;
  }
  if (predicted.max_x.min || predicted.max_x.max) ++n;
  if (predicted.min_x.min || predicted.min_x.max) ++n;
  if (predicted.max_pole_modulus.min || predicted.max_pole_modulus.max) ++n;
  return n;
}

namespace {

using config::MapReader;
using json = nlohmann::json;

json bounds_json(const Bounds& b) {
  json j = json::object();
  if (b.min) j["min"] = *b.min;
  if (b.max) j["max"] = *b.max;
  return j;
}

constexpr double kMetricBound = 1e12;
constexpr std::int64_t kMaxCount = 1'000'000'000;

using config::sample_of;

// {min, max}, at least one, min ≤ max.
Bounds read_bounds(MapReader b, double lo = -kMetricBound, double hi = kMetricBound) {
  Bounds out;
  out.min = b.optional_number("min", lo, hi, false, false);
  out.max = b.optional_number("max", lo, hi, false, false);
  b.finish();
  if (!out.min && !out.max) {
    b.fail_at(b.path(), b.node(), "expected {min: …, max: …} with at least one of them", b.node());
  }
  if (out.min && out.max && *out.min > *out.max) {
    b.fail("max", "a number >= min (" + config::fmt(*out.min) + ")");
  }
  return out;
}

// An event count: n (exactly n) or {min, max} of integers ≥ 0.
Bounds read_count(MapReader& ev, const std::string& kind) {
  const YAML::Node v = ev.raw(kind);
  if (v.IsMap()) {
    MapReader b = ev.child(kind);
    Bounds out;
    if (auto lo = b.optional_integer("min", 0, kMaxCount)) out.min = static_cast<double>(*lo);
    if (auto hi = b.optional_integer("max", 0, kMaxCount)) out.max = static_cast<double>(*hi);
    b.finish();
    if (!out.min && !out.max) {
      b.fail_at(b.path(), b.node(), "expected a count n or {min: …, max: …} with at least one of them", b.node());
    }
    if (out.min && out.max && *out.min > *out.max) b.fail("max", "an integer >= min (" + config::fmt(*out.min) + ")");
    return out;
  }
  const std::int64_t n = ev.integer(kind, std::nullopt, 0, kMaxCount);
  return Bounds{static_cast<double>(n), static_cast<double>(n)};
}

bool event_name_ok(const std::string& k) {
  if (k.empty() || k.size() > 64 || !(k[0] >= 'a' && k[0] <= 'z')) return false;
  for (char c : k) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

template <std::size_t N>
std::vector<std::pair<const char*, std::string>> options_of(const char* const (&names)[N]) {
  std::vector<std::pair<const char*, std::string>> o;
  for (const char* n : names) o.emplace_back(n, n);
  return o;
}

// A window of samples k_from ≤ k < k_to inside the run, at least one sample long.
void check_window(MapReader& m, const WindowExpectation& w, const Scenario& s, const char* from_key,
                  const char* to_key) {
  const std::int64_t n = s.samples();
  const std::int64_t k0 = sample_of(w.from, s.sample_time);
  const std::int64_t k1 = w.to ? sample_of(*w.to, s.sample_time) : n;
  if (k0 >= n) {
    m.fail(from_key, "a time before the end of the run",
           "the run has " + std::to_string(n) + " samples (duration " + config::fmt(s.duration) + " s)");
  }
  if (k1 <= k0) {
    m.fail(to_key, "a time at least one sample_time after " + std::string(from_key) + " (" + config::fmt(w.from) + " s)",
           "windows are whole samples, k = round(t/T_s)");
  }
}

WindowExpectation read_window(MapReader m, const Scenario& s) {
  WindowExpectation w;
  w.signal = m.choice<std::string>("signal", std::nullopt, options_of(kSignals));
  w.stat = m.choice<std::string>("stat", std::nullopt, options_of(kStats));
  w.from = m.number("from", 0.0, 0.0, s.duration);
  w.to = m.optional_number("to", 0.0, s.duration, false, false, "null = the end of the run");
  w.bounds.min = m.optional_number("min", -kMetricBound, kMetricBound, false, false);
  w.bounds.max = m.optional_number("max", -kMetricBound, kMetricBound, false, false);
  m.finish();
  if (!w.bounds.min && !w.bounds.max) m.missing("max", "a bound: min, max or both");
  if (w.bounds.min && w.bounds.max && *w.bounds.min > *w.bounds.max) {
    m.fail("max", "a number >= min (" + config::fmt(*w.bounds.min) + ")");
  }
  check_window(m, w, s, "from", "to");
  return w;
}

void read_predicted(MapReader m, const Scenario& s, PredictedExpectation& p) {
  if (m.has_non_null("stable")) p.stable = m.boolean("stable", false);
  if (m.has("unstable_from")) {
    p.has_unstable_from = true;
    p.unstable_from = m.optional_number("unstable_from", 0.0, s.duration, false, false,
                                        "s, the start of the first unstable segment; null = no unstable segment");
  }
  p.segments = m.optional_integer("segments", 1, 100000);
  const bool joint = m.path().starts_with("axes[");  // a robot's joint (docs/design.md §12)
  if (joint && m.has_non_null("workspace_stable")) p.workspace_stable = m.boolean("workspace_stable", false);
  if (m.has_non_null("max_x")) p.max_x = read_bounds(m.child("max_x"), 0.0, 1e6);
  if (m.has_non_null("min_x")) p.min_x = read_bounds(m.child("min_x"), 0.0, 1e6);
  if (m.has_non_null("max_pole_modulus")) p.max_pole_modulus = read_bounds(m.child("max_pole_modulus"), 0.0, kMetricBound);
  m.finish();
  if (p.empty()) {
    m.fail_at(m.path(), m.node(),
              std::string("expected at least one of stable, unstable_from, segments, max_x, min_x, max_pole_modulus") +
                  (joint ? ", workspace_stable" : ""),
              m.node());
  }
}

}  // namespace

void read_expectations(MapReader& top, Scenario& s) {
  s.expect = Expectations{};
  if (!top.has_non_null("expect")) return;
  MapReader e = top.child("expect");
  Expectations& x = s.expect;
  x.present = true;
  if (e.has_non_null("stable")) x.stable = e.boolean("stable", false);
  if (e.has_non_null("diverged")) x.diverged = e.boolean("diverged", false);
  if (e.has_non_null("complete")) x.complete = e.boolean("complete", false);
  if (e.has_non_null("classification")) {
    x.classification = e.choice<std::string>(
        "classification", std::nullopt,
        {{"decaying", "decaying"}, {"sustained", "sustained"}, {"growing", "growing"}, {"diverged", "diverged"}});
  }
  for (const FigureName& f : kFigures) {
    if (e.has_non_null(f.key)) x.figures.push_back({f.key, read_bounds(e.child(f.key))});
  }
  if (e.has_non_null("windows")) {
    const YAML::Node list = e.raw("windows");
    if (!list.IsSequence()) e.fail("windows", "a list of {signal, stat, from, to, min, max}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      x.windows.push_back(read_window(MapReader(list[i], e.key_path("windows[" + std::to_string(i) + "]"), top.source()), s));
    }
  }
  if (e.has_non_null("max_abs_error_after")) {  // docs/design.md §8 shorthand
    MapReader m = e.child("max_abs_error_after");
    WindowExpectation w;
    w.from = m.number("t", std::nullopt, 0.0, s.duration);
    w.bounds.max = m.number("max", std::nullopt, 0.0, kMetricBound);
    m.finish();
    check_window(m, w, s, "t", "t");
    x.windows.push_back(w);
  }
  if (e.has_non_null("max_abs_current_between")) {
    MapReader m = e.child("max_abs_current_between");
    WindowExpectation w;
    w.signal = "current";
    w.from = m.number("from", std::nullopt, 0.0, s.duration);
    w.to = m.number("to", std::nullopt, 0.0, s.duration);
    w.bounds.max = m.number("max", std::nullopt, 0.0, kMetricBound);
    m.finish();
    check_window(m, w, s, "from", "to");
    x.windows.push_back(w);
  }
  if (e.has_non_null("events")) {
    MapReader ev = e.child("events");
    if (!ev.node().IsMap()) e.fail("events", "a mapping {event kind: count}");
    for (auto it = ev.node().begin(); it != ev.node().end(); ++it) {
      const std::string kind = it->first.Scalar();
      const bool known = std::find(kKnownEventKinds.begin(), kKnownEventKinds.end(), kind) != kKnownEventKinds.end();
      if (!known) {
        const auto guess = closest_match(kind, kKnownEventKinds);
        if (guess || !event_name_ok(kind)) {
          throw ConfigError(top.source().where(ev.key_path(kind), it->first) + ": " + printable(ev.key_path(kind)) +
                            ": unknown event kind" + (guess ? ", did you mean '" + *guess + "'?" : "") +
                            " (expected an event kind of events.jsonl, [a-z][a-z0-9_]*, e.g. fault_start, "
                            "watchdog_trip)");
        }
      }
      x.events.push_back({kind, read_count(ev, kind)});
    }
    ev.finish();
  }
  if (e.has_non_null("predicted")) read_predicted(e.child("predicted"), s, x.predicted);
  e.finish();
  if (x.count() == 0) {
    e.fail_at("expect", top.raw("expect"), "expected at least one expectation (stable, rms_error: {max: …}, events, …)",
              top.raw("expect"));
  }
}

json expectations_json(const Expectations& x) {
  if (!x.present) return nullptr;
  json j = json::object();
  if (x.stable) j["stable"] = *x.stable;
  if (x.diverged) j["diverged"] = *x.diverged;
  if (x.complete) j["complete"] = *x.complete;
  if (x.classification) j["classification"] = *x.classification;
  for (const auto& f : x.figures) j[f.key] = bounds_json(f.bounds);
  if (!x.windows.empty()) {
    json w = json::array();
    for (const auto& v : x.windows) {
      json o{{"signal", v.signal}, {"stat", v.stat}, {"from", v.from}};
      o["to"] = v.to ? json(*v.to) : json(nullptr);
      o.update(bounds_json(v.bounds));
      w.push_back(o);
    }
    j["windows"] = w;
  }
  if (!x.events.empty()) {
    json ev = json::object();
    for (const auto& e : x.events) {
      json b = json::object();
      if (e.count.min) b["min"] = static_cast<std::int64_t>(*e.count.min);
      if (e.count.max) b["max"] = static_cast<std::int64_t>(*e.count.max);
      ev[e.kind] = b;
    }
    j["events"] = ev;
  }
  const auto& p = x.predicted;
  if (!p.empty()) {
    json o = json::object();
    if (p.stable) o["stable"] = *p.stable;
    if (p.workspace_stable) o["workspace_stable"] = *p.workspace_stable;
    if (p.has_unstable_from) o["unstable_from"] = p.unstable_from ? json(*p.unstable_from) : json(nullptr);
    if (p.segments) o["segments"] = *p.segments;
    if (p.max_x.min || p.max_x.max) o["max_x"] = bounds_json(p.max_x);
    if (p.min_x.min || p.min_x.max) o["min_x"] = bounds_json(p.min_x);
    if (p.max_pole_modulus.min || p.max_pole_modulus.max) o["max_pole_modulus"] = bounds_json(p.max_pole_modulus);
    j["predicted"] = o;
  }
  return j;
}

}  // namespace doblab
