#include "core/study/expectation_check.hpp"

#include "core/base/json_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/rundir/run_identity.hpp"
#include "core/rundir/run_output.hpp"

namespace doblab {
namespace {

using json = nlohmann::json;

std::string num(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string bounds_text(const Bounds& b) {
  if (b.min && b.max) return *b.min == *b.max ? "= " + num(*b.min) : "in [" + num(*b.min) + ", " + num(*b.max) + "]";
  if (b.min) return ">= " + num(*b.min);
  return "<= " + num(*b.max);
}

double signal_of(const TrajectoryRow& r, const std::string& name) {
  if (name == "error") return r.q_ref - r.q;
  if (name == "measured_error") return r.q_ref - r.q_meas;
  if (name == "sensor_error") return r.q_meas - r.q;
  if (name == "q") return r.q;
  if (name == "q_ref") return r.q_ref;
  if (name == "qdot") return r.qdot;
  if (name == "q_meas") return r.q_meas;
  if (name == "v_meas") return r.v_meas;
  if (name == "current") return r.current;
  if (name == "current_applied") return r.current_applied;
  if (name == "tau_dis") return r.tau_dis;
  if (name == "tau_dis_hat") return r.tau_dis_hat;
  if (name == "qdd_des") return r.qdd_des;
  throw std::invalid_argument("unknown signal " + name);
}

std::string window_name(const WindowExpectation& w) {
  return w.stat + " " + w.signal + " [" + num(w.from) + " s, " + (w.to ? num(*w.to) + " s)" : "end]");
}

ExpectationResult boolean_result(const std::string& name, bool expected, const json& v) {
  if (!v.is_boolean()) return {name, expected ? "true" : "false", "missing in summary.json", false};
  return {name, expected ? "true" : "false", v.get<bool>() ? "true" : "false", v.get<bool>() == expected};
}

const json& at(const json& j, const char* pointer) {
  static const json null;
  try {
    return j.at(json::json_pointer(pointer));
  } catch (const json::exception&) {
    return null;
  }
}

}  // namespace

std::map<std::string, std::int64_t> count_events(const std::string& path, std::size_t max_line) {
  std::map<std::string, std::int64_t> n;
  LineReader in(path, max_line);
  if (!in.is_open()) throw std::runtime_error("cannot read " + path);
  std::string_view line;
  for (LineReader::Status st; (st = in.next(line)) != LineReader::Status::end;) {
    if (st == LineReader::Status::too_long) throw LineTooLong(in.too_long_message());
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;  // a torn last line is read too
    const json e = json::parse(line.begin(), line.end(), nullptr, false);
    if (e.is_discarded() || !e.is_object() || !e.contains("kind") || !e["kind"].is_string()) {
      throw std::runtime_error(path + ":" + std::to_string(in.number()) + ": not a JSON object with a string \"kind\"");
    }
    ++n[e["kind"].get<std::string>()];
  }
  return n;
}

Observation observe_run(const Scenario& s, const std::string& dir, std::optional<std::size_t> axis) {
  Observation o;
  namespace fs = std::filesystem;
  const std::string sp = dir + "/summary.json", tp = dir + "/trajectory.csv", ep = dir + "/events.jsonl";
  if (const auto mixed = mixed_run_files(dir)) {
    o.summary_error = *mixed;  // every figure then fails naming it
  } else if (!fs::is_regular_file(sp)) {
    o.summary_error = "no summary.json";
  } else if (JsonFile f = read_json_object_file(sp); f.error) {  // bounded in size and depth
    o.summary_error = "summary.json: " + *f.error;
  } else {
    o.summary = std::move(f.value);
  }
  if (axis && o.summary_error.empty()) {  // the joint's figures, the run's completeness
    const nlohmann::json& axes = o.summary["axes"];
    if (!axes.is_array() || *axis >= axes.size() || !axes[*axis].is_object()) {
      o.summary_error = "summary.json has no axes[" + std::to_string(*axis) + "]";
    } else {
      nlohmann::json joint = axes[*axis];
      joint["complete"] = o.summary.value("complete", nlohmann::json(nullptr));
      o.summary = std::move(joint);
    }
  }
  if (!fs::is_regular_file(tp)) {
    o.trajectory_error = "no trajectory.csv";
  } else {
    // every window's statistic in one pass over the file (the trajectory is never held)
    try {
      std::vector<WindowStatistic> stats;
      for (const WindowExpectation& w : s.expect.windows) {
        const auto k_of = [&](double t) { return static_cast<std::int64_t>(std::llround(t / s.sample_time)); };
        stats.emplace_back(w.signal, w.stat, k_of(w.from), w.to ? k_of(*w.to) : s.samples());
      }
      if (axis) {
        for_each_axis_row(tp, [&stats, &axis](std::size_t a, const TrajectoryRow& r) {
          if (a != *axis) return;
          for (auto& st : stats) st.add(r);
        });
      } else if (!stats.empty()) {
        for_each_trajectory_row(tp, [&stats](const TrajectoryRow& r) {
          for (auto& st : stats) st.add(r);
        });
      }
      for (const auto& st : stats) o.window_values.push_back(st.value());
    } catch (const std::exception& e) {
      o.trajectory_error = e.what();
    }
  }
  if (!fs::is_regular_file(ep)) {
    o.events_error = "no events.jsonl";
  } else {
    try {
      o.event_counts = count_events(ep);
    } catch (const LineTooLong&) {
      throw;
    } catch (const std::exception& e) {
      o.events_error = e.what();
    }
  }
  if (!s.robot) o.segments = analysis::predict_segments(s);  // a robot's joints: their own scenario
  return o;
}

WindowStatistic::WindowStatistic(std::string signal, std::string stat, std::int64_t k_from, std::int64_t k_to)
    : signal_(std::move(signal)), stat_(std::move(stat)), k_from_(k_from), k_to_(k_to) {
  (void)signal_of(TrajectoryRow{}, signal_);  // unknown names throw here, not at the first row
}

void WindowStatistic::add(const TrajectoryRow& r) {
  if (r.k < k_from_ || r.k >= k_to_) return;
  const double v = signal_of(r, signal_);
  if (n_ == 0) lo_ = hi_ = v;
  lo_ = std::min(lo_, v);
  hi_ = std::max(hi_, v);
  abs_max_ = std::max(abs_max_, std::abs(v));
  sum_ += v;
  sq_ += v * v;
  last_ = v;
  ++n_;
}

std::optional<double> WindowStatistic::value() const {
  if (n_ == 0) return std::nullopt;
  if (stat_ == "max_abs") return abs_max_;
  if (stat_ == "max") return hi_;
  if (stat_ == "min") return lo_;
  if (stat_ == "mean") return sum_ / static_cast<double>(n_);
  if (stat_ == "rms") return std::sqrt(sq_ / static_cast<double>(n_));
  if (stat_ == "final") return last_;
  throw std::invalid_argument("unknown statistic " + stat_);
}

std::optional<double> window_statistic(const std::vector<TrajectoryRow>& rows, const std::string& signal,
                                       const std::string& stat, std::int64_t k_from, std::int64_t k_to) {
  WindowStatistic w(signal, stat, k_from, k_to);
  for (const TrajectoryRow& r : rows) w.add(r);
  return w.value();
}

std::vector<ExpectationResult> evaluate(const Scenario& s, const Observation& o) {
  const Expectations& x = s.expect;
  std::vector<ExpectationResult> out;
  const json& sum = o.summary;
  const bool have_summary = sum.is_object();
  const std::string no_summary = "missing: " + o.summary_error;

  if (x.stable) {
    const json& d = at(sum, "/diverged");
    const json& c = at(sum, "/observed/classification");
    if (!d.is_boolean() || !c.is_string()) {
      out.push_back({"stable", *x.stable ? "true" : "false", have_summary ? "missing in summary.json" : no_summary, false});
    } else {
      const bool diverged = d.get<bool>();
      const std::string cls = c.get<std::string>();
      // stable: not diverged and decaying; unstable: diverged or growing (sustained is neither).
      const bool pass = *x.stable ? (!diverged && cls == "decaying") : (diverged || cls == "growing");
      out.push_back({"stable", *x.stable ? "true (not diverged, decaying)" : "false (diverged or growing)",
                     std::string(diverged ? "diverged" : "not diverged") + ", " + cls, pass});
    }
  }
  // A run judged against the loop delay it measured (realtime): its verdict is a result too.
  const json& verdict = at(sum, "/verdict");
  if (verdict.is_object() && verdict.value("against", std::string()) == "measured loop delay") {
    char delay[32];
    std::snprintf(delay, sizeof delay, "%.4g", verdict.value("loop_delay_samples", 0.0));
    out.push_back({"prediction at the measured loop delay (" + std::string(delay) + " samples)",
                   verdict.value("predicted", std::string("n/a")), verdict.value("observed", std::string("n/a")),
                   verdict.value("agrees", false)});
  }
  if (x.diverged) out.push_back(boolean_result("diverged", *x.diverged, at(sum, "/diverged")));
  if (x.complete) out.push_back(boolean_result("complete", *x.complete, at(sum, "/complete")));
  if (x.classification) {
    const json& c = at(sum, "/observed/classification");
    out.push_back({"classification", *x.classification, c.is_string() ? c.get<std::string>() : "missing in summary.json",
                   c.is_string() && c.get<std::string>() == *x.classification});
  }
  for (const FigureExpectation& f : x.figures) {
    const char* pointer = "";
    for (const FigureName& n : kFigures) {
      if (f.key == n.key) pointer = n.pointer;
    }
    const json& v = at(sum, pointer);
    ExpectationResult r{f.key, bounds_text(f.bounds), "", false};
    if (!have_summary) {
      r.observed = no_summary;
    } else if (!v.is_number()) {
      r.observed = v.is_null() ? "null" : "not a number in summary.json";
    } else {
      r.observed = num(v.get<double>());
      r.pass = f.bounds.contains(v.get<double>());
    }
    out.push_back(r);
  }
  for (std::size_t i = 0; i < x.windows.size(); ++i) {
    const WindowExpectation& w = x.windows[i];
    ExpectationResult r{window_name(w), bounds_text(w.bounds), "", false};
    const auto k_of = [&](double t) { return static_cast<std::int64_t>(std::llround(t / s.sample_time)); };
    const auto v = i < o.window_values.size()
                       ? o.window_values[i]
                       : window_statistic(o.rows, w.signal, w.stat, k_of(w.from), w.to ? k_of(*w.to) : s.samples());
    if (!o.trajectory_error.empty()) {
      r.observed = "missing: " + o.trajectory_error;
    } else if (!v) {
      r.observed = "no samples in the window";
    } else {
      r.observed = num(*v);
      r.pass = w.bounds.contains(*v);
    }
    out.push_back(r);
  }
  for (const EventExpectation& e : x.events) {
    ExpectationResult r{"events." + e.kind, bounds_text(e.count), "", false};
    if (!o.event_counts) {
      r.observed = "missing: " + o.events_error;
    } else {
      const auto it = o.event_counts->find(e.kind);
      const std::int64_t n = it == o.event_counts->end() ? 0 : it->second;
      r.observed = std::to_string(n);
      r.pass = e.count.contains(static_cast<double>(n));
    }
    out.push_back(r);
  }
  const PredictedExpectation& p = x.predicted;
  const auto first_unstable = std::find_if(o.segments.begin(), o.segments.end(),
                                           [](const analysis::SegmentPrediction& g) { return g.unstable(); });
  const bool all_known = std::all_of(o.segments.begin(), o.segments.end(),
                                     [](const analysis::SegmentPrediction& g) { return g.max_pole_modulus.has_value(); });
  const std::string unknown = "outside the analysis range in a segment";
  if (p.workspace_stable) {  // the joint's summary carries its analysis over the workspace
    const nlohmann::json w = o.summary.is_object() ? o.summary.value("workspace", nlohmann::json()) : nlohmann::json();
    ExpectationResult r{"predicted.workspace_stable", *p.workspace_stable ? "true" : "false", "", false};
    if (!w.is_object() || !w.contains("stable_over_workspace") || !w["stable_over_workspace"].is_boolean()) {
      r.observed = "missing: no workspace analysis in summary.json";
    } else {
      const bool got = w["stable_over_workspace"].get<bool>();
      r.observed = got ? "true" : "false";
      r.pass = got == *p.workspace_stable;
    }
    out.push_back(r);
  }
  if (p.stable) {
    ExpectationResult r{"predicted.stable", *p.stable ? "true (every segment)" : "false (an unstable segment)", "", false};
    if (!all_known) {
      r.observed = unknown;
    } else {
      const bool stable = first_unstable == o.segments.end();
      r.observed = stable ? "stable in " + std::to_string(o.segments.size()) + " segment(s)"
                          : "unstable from " + num(first_unstable->from) + " s";
      r.pass = stable == *p.stable;
    }
    out.push_back(r);
  }
  if (p.has_unstable_from) {
    ExpectationResult r{"predicted.unstable_from",
                        p.unstable_from ? num(*p.unstable_from) + " s (within T_s/2)" : "null (no unstable segment)", "",
                        false};
    if (!all_known) {
      r.observed = unknown;
    } else if (first_unstable == o.segments.end()) {
      r.observed = "null";
      r.pass = !p.unstable_from;
    } else {
      r.observed = num(first_unstable->from) + " s (x = " + num(first_unstable->x) + ")";
      r.pass = p.unstable_from && std::abs(first_unstable->from - *p.unstable_from) <= 0.5 * s.sample_time;
    }
    out.push_back(r);
  }
  if (p.segments) {
    out.push_back({"predicted.segments", "= " + std::to_string(*p.segments), std::to_string(o.segments.size()),
                   static_cast<std::int64_t>(o.segments.size()) == *p.segments});
  }
  if (p.max_x.min || p.max_x.max) {
    double m = 0.0;
    for (const auto& g : o.segments) m = std::max(m, g.x);
    out.push_back({"predicted.max_x", bounds_text(p.max_x), num(m), p.max_x.contains(m)});
  }
  if (p.min_x.min || p.min_x.max) {
    double m = o.segments.empty() ? 0.0 : o.segments.front().x;
    for (const auto& g : o.segments) m = std::min(m, g.x);
    out.push_back({"predicted.min_x", bounds_text(p.min_x), num(m), p.min_x.contains(m)});
  }
  if (p.max_pole_modulus.min || p.max_pole_modulus.max) {
    ExpectationResult r{"predicted.max_pole_modulus", bounds_text(p.max_pole_modulus), "", false};
    if (!all_known) {
      r.observed = unknown;
    } else {
      double m = 0.0;
      for (const auto& g : o.segments) m = std::max(m, *g.max_pole_modulus);
      r.observed = num(m);
      r.pass = p.max_pole_modulus.contains(m);
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace doblab
