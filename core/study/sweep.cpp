#include "core/study/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/dominant_mode.hpp"
#include "core/scenario/config.hpp"
#include "core/rundir/metrics.hpp"
#include "core/base/number_text.hpp"
#include "core/rundir/run_output.hpp"
#include "core/analysis/workspace.hpp"
#include "core/runtime/robot_simulator.hpp"
#include "core/runtime/simulator.hpp"

namespace doblab::analysis {

namespace {

double number(const std::string& text, const std::string& what) {
  const auto v = parse_finite_number(text);
  if (!v) throw std::invalid_argument(what + ": expected a number, got '" + text + "'");
  return *v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<std::string> overrides_for(const SweepSetup& setup, const Assignment& values) {
  std::vector<std::string> o = setup.overrides;
  for (const auto& [k, v] : values) o.push_back(override_text(k, v));
  return o;
}

Assignment with(Assignment fixed, const std::string& key, double v) {
  fixed.emplace_back(key, v);
  return fixed;
}

double midpoint(double a, double b) { return a > 0 && b > 0 ? std::sqrt(a * b) : 0.5 * (a + b); }

}  // namespace

GridAxis parse_grid(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--grid '" + text + "': expected KEY=SPEC (SPEC lo:hi:n, lo:hi:n:log or a,b,c)");
  GridAxis g;
  g.key = text.substr(0, eq);
  g.spec = text.substr(eq + 1);
  const std::string what = "--grid " + g.key;
  if (g.spec.find(':') != std::string::npos) {
    const auto parts = split(g.spec, ':');
    if (parts.size() != 3 && !(parts.size() == 4 && parts[3] == "log"))
      throw std::invalid_argument(what + ": SPEC '" + g.spec + "' must be lo:hi:n or lo:hi:n:log");
    const double lo = number(parts[0], what + " lo");
    const double hi = number(parts[1], what + " hi");
    const double n = number(parts[2], what + " n");
    if (!(n >= 1 && n <= 10000 && n == std::floor(n)))
      throw std::invalid_argument(what + ": n must be an integer in [1, 10000], got " + parts[2]);
    g.log = parts.size() == 4;
    if (g.log && !(lo > 0 && hi > 0)) throw std::invalid_argument(what + ": a log grid needs lo > 0 and hi > 0");
    const int count = static_cast<int>(n);
    for (int i = 0; i < count; ++i) {
      const double t = count == 1 ? 0.0 : double(i) / (count - 1);
      g.values.push_back(g.log ? lo * std::pow(hi / lo, t) : lo + (hi - lo) * t);
    }
  } else {
    for (const auto& part : split(g.spec, ',')) g.values.push_back(number(part, what));
    if (g.values.size() > 10000) throw std::invalid_argument(what + ": at most 10000 values");
  }
  return g;
}

std::string override_text(const std::string& key, double value) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", value);
  return key + "=" + b;
}

std::int64_t observation_samples(double rate) {
  const double n = std::abs(rate) > 0 ? 14.0 / std::abs(rate) : 2e5;
  return static_cast<std::int64_t>(std::clamp(n, 2000.0, 200000.0));
}

namespace {
// The loop a point predicts: the scenario's, or a robot's joint at M_ii of the initial
// configuration (its decoupled loop, docs/design.md §12).
Scenario predicted_loop(const Scenario& s, const SweepSetup& setup) {
  if (!s.robot) return s;
  if (setup.joint >= s.axes.size()) {
    throw std::invalid_argument("--joint " + std::to_string(setup.joint) + ": the robot has axes 0.." +
                                std::to_string(s.axes.size() - 1));
  }
  return decoupled_joint(s, setup.joint, joint_range(s, setup.joint).inertia_initial);
}

// A robot's simulate, the joint's rows measured against its decoupled loop.
Observation observe_joint(const Scenario& s, const SweepSetup& setup) {
  const Scenario loop = predicted_loop(s, setup);  // RunMetrics keeps a reference to it
  RunMetrics m(loop);
  const RobotSimulation r = simulate_robot(s, [&](std::size_t axis, const SampleRecord& rec) {
    if (axis == setup.joint) m.add(trajectory_row(rec));
  });
  const Summary sum = m.summary(r.diverged, r.t_diverge);
  return Observation{sum.observed.rate, sum.observed.classification, sum.samples, sum.diverged, ""};
}
}  // namespace

std::optional<bool> predicted_stable(const SweepSetup& setup, const Assignment& values) {
  try {
    const Scenario s = load_scenario(setup.config, overrides_for(setup, values));
    const LoopParams p = LoopParams::from(predicted_loop(s, setup));
    check_analysis_range(p);
    return outer_stable(p, plant_model(p, true));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

SweepPoint evaluate_point(const SweepSetup& setup, const Assignment& values) {
  SweepPoint pt;
  pt.values = values;
  try {
    Scenario s = load_scenario(setup.config, overrides_for(setup, values));
    const LoopParams p = LoopParams::from(predicted_loop(s, setup));
    check_analysis_range(p);
    const OuterLoopResult out = analyze_outer(p);
    if (s.robot) pt.workspace_stable = analyze_joints(s).at(setup.joint).stable_over_workspace;
    pt.max_pole_modulus = out.max_pole_modulus;
    pt.predicted_rate = out.dominant.growth_rate;
    pt.zeta = out.dominant.zeta;
    pt.omega_n = out.dominant.omega_n;
    pt.time_constant = out.dominant.time_constant;
    pt.gain_margin = out.position.gain_margin;
    pt.phase_margin_deg = out.position.phase_margin_deg;
    pt.delay_margin_samples = out.input.delay_margin_samples;
    pt.predicted_stable = out.stable;
    pt.predicted_class = out.stable ? "decaying" : "growing";
    if (!setup.observe) return pt;
    const std::int64_t n = observation_samples(pt.predicted_rate);
    // As overrides too (exact: %.17g round-trips), so that an Observer's run gets this scenario.
    std::vector<std::string> observed_overrides = overrides_for(setup, values);
    observed_overrides.push_back(override_text("duration", static_cast<double>(n) * s.sample_time));
    observed_overrides.push_back(override_text("divergence_bound", std::max(s.divergence_bound, setup.divergence_bound)));
    s.duration = static_cast<double>(n) * s.sample_time;
    s.divergence_bound = std::max(s.divergence_bound, setup.divergence_bound);
    Observation o;
    if (setup.observer) {
      o = setup.observer(s, observed_overrides);
    } else if (s.robot) {
      o = observe_joint(s, setup);
    } else {
      const SimulationResult r = simulate(s);
      const Summary sum = summarize(s, trajectory_rows(r), r.diverged, r.t_diverge);
      o = Observation{sum.observed.rate, sum.observed.classification, sum.samples, sum.diverged, ""};
    }
    pt.observed = true;
    pt.observed_rate = o.rate;
    pt.observed_class = o.classification;
    pt.samples = o.samples;
    pt.diverged = o.diverged;
    pt.run_dir = o.run_dir;
    const bool unresolvable = std::abs(pt.predicted_rate) * static_cast<double>(n) < 0.05;
    pt.agree = classes_agree(pt.observed_class, pt.predicted_class) || (pt.observed_class == "sustained" && unresolvable);
  } catch (const std::exception& e) {
    pt.error = e.what();
  }
  return pt;
}

std::optional<double> bisect_predicted(const SweepSetup& setup, const Assignment& fixed, const std::string& key,
                                       double a, double b) {
  auto sa = predicted_stable(setup, with(fixed, key, a));
  auto sb = predicted_stable(setup, with(fixed, key, b));
  if (!sa || !sb || *sa == *sb) return std::nullopt;
  for (int i = 0; i < 200 && std::abs(b - a) > 1e-9 * std::max(std::abs(a), std::abs(b)); ++i) {
    const double m = midpoint(a, b);
    const auto sm = predicted_stable(setup, with(fixed, key, m));
    if (!sm) return std::nullopt;
    (*sm == *sa ? a : b) = m;
  }
  return midpoint(a, b);
}

std::optional<double> bisect_observed(const SweepSetup& setup, const Assignment& fixed, const std::string& key,
                                      double a, double b, int& observations) {
  SweepSetup s = setup;
  s.observe = true;
  auto observe = [&](double v) {
    ++observations;
    return evaluate_point(s, with(fixed, key, v));
  };
  const SweepPoint pa = observe(a);
  const SweepPoint pb = observe(b);
  auto definite = [](const SweepPoint& p) { return definite_class(p.observed_class); };
  auto unstable = [](const SweepPoint& p) { return unstable_class(p.observed_class); };
  if (!definite(pa) || !definite(pb) || unstable(pa) == unstable(pb)) return std::nullopt;
  for (int i = 0; i < 40 && std::abs(b - a) > kObservedResolution * std::max(std::abs(a), std::abs(b)); ++i) {
    const double m = midpoint(a, b);
    const SweepPoint pm = observe(m);
    if (!pm.error.empty()) return std::nullopt;
    if (!definite(pm)) return m;  // sustained: the observation cannot resolve further
    (unstable(pm) == unstable(pa) ? a : b) = m;
  }
  return midpoint(a, b);
}

nlohmann::json point_json(const SweepPoint& p) {
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); };
  json values = json::object();
  for (const auto& [k, v] : p.values) values[k] = v;
  json j{{"values", values}};
  if (!p.error.empty()) {
    j["error"] = p.error;
    return j;
  }
  j["predicted"] = json{{"max_pole_modulus", p.max_pole_modulus},
                        {"growth_rate_per_sample", std::isfinite(p.predicted_rate) ? json(p.predicted_rate) : json(nullptr)},
                        {"zeta", p.zeta},
                        {"omega_n", p.omega_n},
                        {"time_constant", opt(p.time_constant)},
                        {"gain_margin", opt(p.gain_margin)},
                        {"phase_margin_deg", opt(p.phase_margin_deg)},
                        {"delay_margin_samples", opt(p.delay_margin_samples)},
                        {"stable", p.predicted_stable},
                        {"classification", p.predicted_class}};
  if (p.workspace_stable) j["predicted"]["workspace_stable"] = *p.workspace_stable;
  if (p.observed) {
    j["observed"] = json{{"growth_rate_per_sample", opt(p.observed_rate)},
                         {"classification", p.observed_class},
                         {"samples", p.samples},
                         {"diverged", p.diverged}};
    if (!p.run_dir.empty()) j["observed"]["run_dir"] = p.run_dir;
    j["agree"] = p.agree;
  }
  return j;
}

SweepPoint point_from_json(const nlohmann::json& j, const std::vector<std::string>& keys) {
  using nlohmann::json;
  auto num = [](const json& o, const char* k) { return o.contains(k) && o[k].is_number() ? o[k].get<double>() : 0.0; };
  auto opt = [](const json& o, const char* k) {
    return o.contains(k) && o[k].is_number() ? std::optional(o[k].get<double>()) : std::nullopt;
  };
  SweepPoint p;
  for (const std::string& k : keys) p.values.emplace_back(k, j.at("values").at(k).get<double>());
  if (j.contains("error")) {
    p.error = j["error"].get<std::string>();
    return p;
  }
  const json& pr = j.at("predicted");
  p.max_pole_modulus = num(pr, "max_pole_modulus");
  // null is a non-finite ln max|p|: −inf at max|p| = 0, +inf beyond every finite modulus
  p.predicted_rate = pr["growth_rate_per_sample"].is_number() ? pr["growth_rate_per_sample"].get<double>()
                     : p.max_pole_modulus > 0.0 ? std::numeric_limits<double>::infinity()
                                                : -std::numeric_limits<double>::infinity();
  p.zeta = num(pr, "zeta");
  p.omega_n = num(pr, "omega_n");
  p.time_constant = opt(pr, "time_constant");
  p.gain_margin = opt(pr, "gain_margin");
  p.phase_margin_deg = opt(pr, "phase_margin_deg");
  p.delay_margin_samples = opt(pr, "delay_margin_samples");
  p.predicted_stable = pr.at("stable").get<bool>();
  p.predicted_class = pr.at("classification").get<std::string>();
  if (pr.contains("workspace_stable") && pr["workspace_stable"].is_boolean()) p.workspace_stable = pr["workspace_stable"].get<bool>();
  if (j.contains("observed")) {
    const json& ob = j["observed"];
    p.observed = true;
    p.observed_rate = opt(ob, "growth_rate_per_sample");
    p.observed_class = ob.at("classification").get<std::string>();
    p.samples = ob.at("samples").get<std::int64_t>();
    p.diverged = ob.at("diverged").get<bool>();
    if (ob.contains("run_dir")) p.run_dir = ob["run_dir"].get<std::string>();
    p.agree = j.at("agree").get<bool>();
  }
  return p;
}

void explain_difference(const SweepSetup& setup, Boundary& b) {
  b.differs = b.predicted && b.observed && std::abs(*b.observed - *b.predicted) > kObservedResolution * std::abs(*b.predicted);
  if (!b.differs) return;
  b.outside_model = outside_linear_model(load_scenario(setup.config, overrides_for(setup, with(b.fixed, b.key, *b.observed))));
}

nlohmann::json boundary_json(const Boundary& b) {
  using nlohmann::json;
  json fixed = json::object();
  for (const auto& [k, v] : b.fixed) fixed[k] = v;
  json j{{"key", b.key},
         {"fixed", fixed},
         {"bracket", json::array({b.lo, b.hi})},
         {"predicted", b.predicted ? json(*b.predicted) : json(nullptr)},
         {"observed", b.observed ? json(*b.observed) : json(nullptr)},
         {"observations", b.observations},
         {"branch", b.branch}};
  if (b.predicted && b.observed) j["relative_difference"] = (*b.observed - *b.predicted) / std::abs(*b.predicted);
  if (b.differs) j["outside_model"] = b.outside_model;  // [] : nothing configured explains it
  return j;
}

std::string csv_header(const std::vector<GridAxis>& axes) {
  std::string h;
  for (const auto& a : axes) h += a.key + ",";
  return h +
         "max_pole_modulus,predicted_growth_rate,zeta,omega_n,time_constant,gain_margin,phase_margin_deg,"
         "delay_margin_samples,predicted_class,observed_growth_rate,observed_class,agree,samples,diverged,error\n";
}

std::string csv_row(const SweepPoint& p) {
  std::ostringstream o;
  o.precision(12);
  auto opt = [&](const std::optional<double>& v) {
    if (v && std::isfinite(*v)) o << *v;
    o << ',';
  };
  for (const auto& [k, v] : p.values) o << v << ',';
  if (!p.error.empty()) {
    std::string e = p.error;
    std::replace(e.begin(), e.end(), '"', '\'');
    std::replace(e.begin(), e.end(), '\n', ' ');
    o << ",,,,,,,,,,,,,,\"" << e << "\"\n";
    return o.str();
  }
  o << p.max_pole_modulus << ',';
  opt(p.predicted_rate);
  o << p.zeta << ',' << p.omega_n << ',';
  opt(p.time_constant);
  opt(p.gain_margin);
  opt(p.phase_margin_deg);
  opt(p.delay_margin_samples);
  o << p.predicted_class << ',';
  opt(p.observed_rate);
  o << p.observed_class << ',' << (p.observed ? (p.agree ? "true" : "false") : "") << ',' << p.samples << ','
    << (p.diverged ? "true" : "false") << ",\n";
  return o.str();
}

}  // namespace doblab::analysis
