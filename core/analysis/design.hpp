// `doblab design`: the systematic synthesis of the paper (Section III), robust over an inertia
// uncertainty J_m ∈ [J_lo, J_hi] (K_τn = K_τ, so α = J_mn/J_m ∈ [J_mn/J_hi, J_mn/J_lo]):
//   Eq. 13/14 for the worst case (largest α):  J_mn·g·T_s/J_lo ≤ x_max = min(2(1−Γ_S), 2/(1+Γ_T))
//   outer loop stable for every J_m:           [J_mn/J_hi, J_mn/J_lo] ⊂ one stable α interval
//                                              (α_lo(g), α_hi(g)) of the discrete loop (with delay)
//   ⇒ admissible nominal inertia  J_mn ∈ [J_hi·α_lo(g),  J_lo·min(α_hi(g), x_max/(g·T_s))]
//   (with viscous friction b the intervals depend on J_m through β = b/J_m: α_lo at J_hi, α_hi at
//   J_lo; the report's worst case over 9 inertias of the range checks the inside);
// g_DOb is the largest g (≤ the cap, default 1/T_s) for which that range is not empty (scan on a
// log grid, then bisection). The recommended J_mn is the geometric mean of the range at a design
// bandwidth g_design = margin·g_max (default margin 0.8), and the report gives what is left:
// the range ratio, the worst max |pole|, the worst ‖S_i‖∞, ‖T_i‖∞ over the inertia range.
// Every limit above is taken with a relative margin m (DesignRequest::margin, default 10 %):
// the design never sits on Eq. 13/14 or on a stability boundary. Within the range the J_mn
// search prefers phase lead of C_i (α > 1/(1+g·T_s) at J_hi) and flags a range that has none.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/analysis/loop_model.hpp"

namespace doblab::analysis {

// Request limits that keep a design run to seconds (every step is an interval scan).
constexpr double kMaxDesignDelaySamples = 50.0;
constexpr double kMaxDesignBandwidthTs = 100.0;  // --max-bandwidth ≤ 100/T_s
constexpr double kPhaseLeadMargin = 0.01;         // α ≥ 1.01/(1+g·T_s) at J_hi counts as lead

struct DesignRequest {
  double sample_time = 1e-4;
  double inertia_lo = 0.0;
  double inertia_hi = 0.0;
  double torque_constant = 1.0;
  double gamma_s = 0.5;
  double gamma_t = 0.5;
  double kp = 1000.0;
  double kd = 25.0;
  double delay_samples = 0.0;
  double viscous = 0.0;  // b, N·m·s/rad: in G_P with β = b/J_m at each inertia of the range
  std::optional<double> max_bandwidth;  // default 1/T_s
  double bandwidth_margin = 0.8;        // g_design = margin·g_max, in (0, 1]
  // Kept off every boundary, relative: x ≤ (1 − m)·x_max (Eq. 13/14) and α inside
  // [(1 + m)·α_lo, (1 − m)·α_hi] of the stable interval, at every inertia of the range; [0, 0.5).
  double margin = 0.1;
  std::string delay_source;  // where delay_samples came from ("" = given)
  // Inner constraint from the loop's numerical Eq. 13/14 limit (with the delay) instead of the
  // no-delay closed form x ≤ x_max (the CLI turns it on whenever the delay is not 0).
  bool numerical_inner = false;
  // J_mn inside the admissible range: the one with the smallest worst-case ‖S_o‖∞ (position
  // break) over the inertia range (true), or the geometric mean of the range (false).
  bool minimise_worst_sensitivity = false;
  std::string source;  // the scenario it was read from, if any
};

struct InertiaRange {
  double lo = 0.0;
  double hi = 0.0;
};

struct DesignResult {
  DesignRequest request;
  double x_max = 0.0;
  bool feasible = false;
  double g_max = 0.0;
  bool limited_by_cap = false;
  std::optional<InertiaRange> range_at_g_max;
  double g_design = 0.0;
  std::optional<InertiaRange> range_at_design;
  double nominal_inertia = 0.0;  // recommended J_mn at g_design
  // What is left at (g_design, J_mn) over J_m ∈ [J_lo, J_hi]:
  double worst_max_pole_modulus = 0.0;
  double worst_s_peak = 0.0;
  double worst_t_peak = 0.0;
  double worst_x = 0.0;
  double range_ratio = 0.0;  // J_mn,max/J_mn,min at g_design (1 = no margin)
  std::optional<double> x_max_loop;  // numerical Eq. 13/14 x limit at g_design (with the delay)
  // Outer loop over the 9 inertias: worst ‖S_o‖∞ (position break), smallest gain and phase
  // margins (position break) and delay margin (plant-input break).
  double worst_so_peak = 0.0;
  std::optional<double> worst_gain_margin;
  std::optional<double> worst_phase_margin_deg;
  std::optional<double> worst_delay_margin_samples;
  // C_i = α((1+gT_s)z − 1)/(z − (1−x)) leads in phase iff α > 1/(1+g·T_s): over the whole range iff
  // J_mn > J_hi/(1+g·T_s). The J_mn search keeps to the part of the admissible range above
  // (1 + kPhaseLeadMargin) times that when it is not empty (phase_lead; at the bound itself C_i's
  // zero cancels its pole: no lead), else it is flagged in warnings.
  double phase_lead_min_inertia = 0.0;
  bool phase_lead = false;
  std::vector<std::string> warnings;
};

// Throws std::invalid_argument on an inconsistent request.
DesignResult design(const DesignRequest& r);
std::optional<InertiaRange> admissible_nominal_inertia(const DesignRequest& r, double g);

// The scenario lines to paste (controller: nominal_inertia, dob, pd).
std::string yaml_snippet(const DesignResult& d);
nlohmann::json to_json(const DesignResult& d);
std::string human_report(const DesignResult& d);

}  // namespace doblab::analysis
