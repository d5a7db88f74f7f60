#include "core/analysis/workspace.hpp"

#include <algorithm>
#include <cstdio>

namespace doblab::analysis {

namespace {

double alpha_at(const AxisParams& a, double inertia) {
  return a.controller.nominal_inertia * a.plant.torque_constant / (inertia * a.controller.nominal_torque_constant);
}

// The payload phases in time order: the initial payload from 0, then each payload_change.
std::vector<PayloadPhase> payload_phases(const Scenario& s) {
  std::vector<PayloadPhase> phases{{s.robot->arm.payload, 0.0, 0.0, 0.0}};
  std::vector<const Fault*> changes;
  for (const Fault& f : s.faults.faults) {
    if (f.kind == FaultKind::payload_change) changes.push_back(&f);
  }
  std::stable_sort(changes.begin(), changes.end(), [](const Fault* a, const Fault* b) { return a->k_from < b->k_from; });
  for (const Fault* f : changes) phases.push_back({*f->value, static_cast<double>(f->k_from) * s.sample_time, 0.0, 0.0});
  return phases;
}

}  // namespace

JointRange joint_range(const Scenario& s, std::size_t i) {
  JointRange r;
  const AxisParams& a = s.axes.at(i);
  if (s.robot->model == RobotModel::independent) {
    r.phases = {{0.0, 0.0, a.plant.inertia, a.plant.inertia}};
    r.inertia_min = r.inertia_max = r.inertia_initial = a.plant.inertia;
  } else {
    r.phases = payload_phases(s);
    for (PayloadPhase& p : r.phases) {
      Planar2rParams arm = s.robot->arm;
      arm.payload = p.payload;
      std::tie(p.inertia_min, p.inertia_max) = Planar2r(arm).diagonal_range(static_cast<int>(i));
    }
    r.inertia_min = r.phases[0].inertia_min;
    r.inertia_max = r.phases[0].inertia_max;
    for (const PayloadPhase& p : r.phases) {
      r.inertia_min = std::min(r.inertia_min, p.inertia_min);
      r.inertia_max = std::max(r.inertia_max, p.inertia_max);
    }
    const Eigen::Vector2d q0(s.axes[0].plant.initial_position, s.axes[1].plant.initial_position);
    r.inertia_initial = Planar2r(s.robot->arm).mass(q0)(static_cast<int>(i), static_cast<int>(i));
  }
  r.alpha_min = alpha_at(a, r.inertia_max);
  r.alpha_max = alpha_at(a, r.inertia_min);
  r.alpha_initial = alpha_at(a, r.inertia_initial);
  return r;
}

Scenario decoupled_joint(const Scenario& s, std::size_t i, double inertia) {
  Scenario j = axis_scenario(s, i);
  j.plant.inertia = inertia;
  j.faults = {};  // payload phases are the range's, not the single-axis loop's
  return j;
}

std::vector<JointAnalysis> analyze_joints(const Scenario& s, const AnalysisOptions& options) {
  std::vector<JointAnalysis> out;
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    JointAnalysis j;
    j.joint = i;
    j.range = joint_range(s, i);
    j.at_min = analyze(decoupled_joint(s, i, j.range.inertia_min), options);
    j.at_max = analyze(decoupled_joint(s, i, j.range.inertia_max), options);
    j.at_initial = analyze(decoupled_joint(s, i, j.range.inertia_initial), options);
    j.interval = interval_containing(j.at_initial.alpha_intervals, j.range.alpha_initial);
    j.stable_over_workspace = j.interval && j.interval->lo <= j.range.alpha_min &&
                              (!j.interval->hi || j.range.alpha_max <= *j.interval->hi) && j.at_min.outer.stable &&
                              j.at_max.outer.stable;
    out.push_back(std::move(j));
  }
  return out;
}

namespace {
nlohmann::json end_json(const AnalysisResult& r, double inertia) {
  return {{"inertia", inertia},
          {"alpha", r.alpha},
          {"x", r.x},
          {"max_pole_modulus", r.outer.max_pole_modulus},
          {"verdict", r.outer.stable ? "stable" : "unstable"},
          {"inner_stable", r.inner.stable},
          {"x_max", r.inner.x_max},
          {"flags", r.flags}};
}
}  // namespace

nlohmann::json joints_json(const std::vector<JointAnalysis>& joints) {
  nlohmann::json out = nlohmann::json::array();
  for (const JointAnalysis& j : joints) {
    nlohmann::json phases = nlohmann::json::array();
    for (const PayloadPhase& p : j.range.phases) {
      phases.push_back({{"payload", p.payload}, {"from", p.from}, {"inertia_min", p.inertia_min}, {"inertia_max", p.inertia_max}});
    }
    out.push_back({{"joint", j.joint},
                   {"inertia", {{"min", j.range.inertia_min}, {"max", j.range.inertia_max}, {"initial", j.range.inertia_initial}}},
                   {"alpha", {{"min", j.range.alpha_min}, {"max", j.range.alpha_max}, {"initial", j.range.alpha_initial}}},
                   {"payload_phases", phases},
                   {"at_inertia_min", end_json(j.at_min, j.range.inertia_min)},
                   {"at_inertia_max", end_json(j.at_max, j.range.inertia_max)},
                   {"at_initial", end_json(j.at_initial, j.range.inertia_initial)},
                   {"alpha_intervals", intervals_json(j.at_initial.alpha_intervals)},
                   {"stable_over_workspace", j.stable_over_workspace}});
  }
  return out;
}

std::string joints_report(const Scenario& s, const std::vector<JointAnalysis>& joints) {
  std::string text = "robot " + std::string(to_string(s.robot->model)) + ", " + std::to_string(joints.size()) +
                     " joint(s): each joint's decoupled loop at J_m = M_ii over the workspace (docs/analysis.md)\n";
  char line[400];
  for (const JointAnalysis& j : joints) {
    std::snprintf(line, sizeof line, "\njoint %zu: M_ii in [%.10g, %.10g] kg*m^2, initial %.10g; alpha in [%.10g, %.10g], initial %.10g\n",
                  j.joint, j.range.inertia_min, j.range.inertia_max, j.range.inertia_initial, j.range.alpha_min,
                  j.range.alpha_max, j.range.alpha_initial);
    text += line;
    const std::pair<const char*, const AnalysisResult*> ends[] = {
        {"at M_ii,min", &j.at_min}, {"at M_ii,max", &j.at_max}, {"initial", &j.at_initial}};
    for (const auto& [name, r] : ends) {
      std::snprintf(line, sizeof line, "  %-12s alpha %-12.6g x %-12.6g max|p| %-14.10g %s\n", name, r->alpha, r->x,
                    r->outer.max_pole_modulus, r->outer.stable ? "stable" : "UNSTABLE");
      text += line;
    }
    std::string interval = "none (unstable at the initial configuration)";
    if (j.interval) {
      char hi[32] = "inf";
      if (j.interval->hi) std::snprintf(hi, sizeof hi, "%.10g", *j.interval->hi);
      std::snprintf(line, sizeof line, "[%.10g, %s]", j.interval->lo, hi);
      interval = line;
    }
    text += "  stable alpha interval at the initial configuration: " + interval + "\n";
    text += std::string("  ") + (j.stable_over_workspace ? "stable over the workspace" : "NOT stable over the workspace") + "\n";
  }
  text += "\noutside the model: the coupling's velocity terms, gravity and the rate at which M_ii(q) changes\n"
          "(each joint is analysed at frozen configurations; the run shows the arm moving between them)\n";
  return text;
}

}  // namespace doblab::analysis
