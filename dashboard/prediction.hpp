// Prediction beside the observation (docs/design.md §9), from core/analysis:
//   verdict        closed outer-loop poles: max |p|, stable ⇔ max |p| < 1; the dominant pole p as
//                  s = ln(p)/T_s: ω_n = |s|, ζ = −Re(s)/|s|; ln max|p| is the predicted envelope
//                  growth rate per sample (< 0 decays); the inner DOb pole and Eq. 13/14;
//   response       the linear model's response to the same reference and load: the core simulator
//                  on the scenario with every nonlinear or random element removed (friction, sine
//                  load kept — it is linear —, current limit, encoder quantisation, velocity noise,
//                  jitter, loss), in lockstep timing (the discrete model with the configured
//                  delays, what the analysis describes), decimated to max_points. Needs the full scenario.
// A run directory without scenario.resolved.yaml still gets the verdict: the loop parameters are
// in summary.json's scenario block (scenario_from_summary).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/rundir/mcap_export.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::dashboard {

// The scenario with only the linear part of the loop left.
Scenario linear_part(const Scenario& s);

// Loop parameters from summary.json's "scenario" block; nullopt if it lacks them.
std::optional<Scenario> scenario_from_summary(const nlohmann::json& summary);

// {"max_pole_modulus", "stable", "verdict", "ln_max_pole", "dominant": {re, im, modulus, zeta, wn},
//  "inner_pole", "eq13", "eq14", "x", "x_max", "flags": [...]}
nlohmann::json predicted_verdict(const Scenario& s);

// Every sample of simulate(linear_part(s)): the MCAP export's /doblab/predicted.
std::vector<PredictedSample> predicted_samples(const Scenario& s);

// {"t": [...], "q": [...], "q_ref": [...]} of predicted_samples(s), at most max_points.
nlohmann::json predicted_response(const Scenario& s, std::size_t max_points);

}  // namespace doblab::dashboard
