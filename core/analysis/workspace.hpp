// The analysis of each joint of a robot over its workspace (docs/design.md §12). Joint i's DOb
// sees everything but J_mn,i·q̈_i as disturbance (coupling, gravity, M_ii(q) − J_mn,i), so its
// decoupled loop is the single-axis loop with J_m = M_ii(q) and
//   α_i(q) = J_mn,i·K_τ,i/(M_ii(q)·K_τn,i).
// M_11 = a1 + 2·a2·cos q2 + J_m,1 ranges over [a1 − 2a2 + J_m,1, a1 + 2a2 + J_m,1] with q2; M_22 is
// constant; with payload changes each payload phase has its range and the joint their union.
// The joint is stable over the workspace when the stable α interval that holds α at the initial
// configuration contains [α_min, α_max] (α_min at M_ii,max). An `independent` axis has M_ii = J_m.
// Outside the model: the coupling's velocity terms, gravity and how fast M_ii(q) changes (the
// analysis is of the frozen configurations, not of the arm moving between them).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/analysis/analyzer.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::analysis {

struct PayloadPhase {
  double payload = 0.0;  // kg
  double from = 0.0;     // s
  double inertia_min = 0.0, inertia_max = 0.0;  // M_ii over q in this phase
};

struct JointRange {
  std::vector<PayloadPhase> phases;  // one per payload phase (one without payload changes)
  double inertia_min = 0.0, inertia_max = 0.0, inertia_initial = 0.0;  // the union; M_ii(q0)
  double alpha_min = 0.0, alpha_max = 0.0, alpha_initial = 0.0;
};

// M_ii's range over the workspace and the payload phases, joint i.
JointRange joint_range(const Scenario& s, std::size_t i);
// Joint i as a single-axis scenario with J_m = `inertia` (its decoupled loop).
Scenario decoupled_joint(const Scenario& s, std::size_t i, double inertia);

struct JointAnalysis {
  std::size_t joint = 0;
  JointRange range;
  AnalysisResult at_min, at_max, at_initial;  // at M_ii,min, M_ii,max and M_ii(q0)
  std::optional<StableInterval> interval;     // the stable α interval holding α_initial
  bool stable_over_workspace = false;
};

std::vector<JointAnalysis> analyze_joints(const Scenario& s, const AnalysisOptions& options = {});
nlohmann::json joints_json(const std::vector<JointAnalysis>& joints);
std::string joints_report(const Scenario& s, const std::vector<JointAnalysis>& joints);

}  // namespace doblab::analysis
