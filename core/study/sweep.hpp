// Sweeps (docs/design.md §11): predict, then observe, over a grid of config keys.
//   grid SPEC    lo:hi:n (linear), lo:hi:n:log (geometric, lo, hi > 0) or a,b,c (a list);
//                1 ≤ n ≤ 10000; the values are applied as `--set KEY=value` overrides through
//                load_scenario (core/scenario/config), so every key the config knows can be swept;
//   prediction   closed outer loop with the configured delay: max|p|, ln max|p|, the dominant
//                ζ, ω_n, time constant (dominant_mode.hpp), margins at both breaks, verdict;
//   observation  simulate() for N = clamp(14/|ln max|p||, 2000, 200000) samples (≈ 14 e-folds of
//                the predicted dominant mode, so a predicted growth or decay shows), with a
//                divergence bound of 1e12 rad (room for the growth to be fitted), then the
//                envelope fit of summarize (envelope_growth.hpp): rate and class; or the same
//                scenario observed by an Observer (`--observe run`: a distributed lockstep
//                `doblab run`, cli/sweep.cpp), given the overrides that make it;
//   agreement    observed class == predicted class (sustained counts as agreeing with either
//                when |ln max|p||·N < 0.05, i.e. the run cannot tell);
//   boundaries   predicted: bisection of the analysis verdict between two neighbouring grid
//                values with different predicted classes (relative 1e-9); observed (--refine):
//                bisection of the observed class (simulate at each midpoint) to a relative
//                bracket of 1e-3, or until the midpoint is `sustained` (the observation cannot
//                resolve further; that midpoint is the boundary).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/scenario/scenario.hpp"

namespace doblab::analysis {

struct GridAxis {
  std::string key;
  std::string spec;
  std::vector<double> values;
  bool log = false;
};

// "KEY=SPEC"; throws std::invalid_argument with a message naming the part that is wrong.
GridAxis parse_grid(const std::string& text);

// One observation of a point's scenario.
struct Observation {
  std::optional<double> rate;  // envelope growth rate per sample
  std::string classification;  // decaying | sustained | growing | unknown
  std::int64_t samples = 0;
  bool diverged = false;
  std::string run_dir;  // where an Observer left its record ("" for simulate)
};
// Observes the scenario `config` + `overrides` (the user's --set, the grid values, the
// observation's duration and divergence bound) = `s`. Throws std::exception on failure.
using Observer = std::function<Observation(const Scenario& s, const std::vector<std::string>& overrides)>;

struct SweepSetup {
  std::string config;
  std::vector<std::string> overrides;  // the user's --set, applied before the grid values
  bool observe = true;
  Observer observer;  // empty: simulate() in this process
  // The observation's divergence bound (room for a growth to be fitted). A distributed run needs
  // less: its nodes reject |q| or |v| > 1e12 as absurd (sample_check.hpp), so `--observe run`
  // stops at 1e6 rad, before the velocity of a fast growth reaches 1e12.
  double divergence_bound = 1e12;
  // A robot (docs/design.md §12): the joint whose decoupled loop at M_ii of the initial
  // configuration is predicted, and whose rows of the robot's simulate are observed.
  std::size_t joint = 0;
};

using Assignment = std::vector<std::pair<std::string, double>>;

struct SweepPoint {
  Assignment values;
  std::string error;  // non-empty: the point could not be evaluated (config or range error)
  // prediction
  double max_pole_modulus = 0.0;
  double predicted_rate = 0.0;
  double zeta = 0.0;
  double omega_n = 0.0;
  std::optional<double> time_constant;
  std::optional<double> gain_margin;
  std::optional<double> phase_margin_deg;
  std::optional<double> delay_margin_samples;
  bool predicted_stable = false;
  std::string predicted_class;
  std::optional<bool> workspace_stable;  // a robot's joint: stable over its whole M_ii range
  // observation
  bool observed = false;
  std::optional<double> observed_rate;
  std::string observed_class;
  std::int64_t samples = 0;
  bool diverged = false;
  bool agree = false;
  std::string run_dir;  // the observing run's directory (--observe run)
};

std::string override_text(const std::string& key, double value);  // "key=%.17g"
// Observation length for a predicted growth rate (samples).
std::int64_t observation_samples(double predicted_rate);

SweepPoint evaluate_point(const SweepSetup& setup, const Assignment& values);
// Predicted stability at one assignment (analysis only); nullopt when the point is invalid.
std::optional<bool> predicted_stable(const SweepSetup& setup, const Assignment& values);

struct Boundary {
  Assignment fixed;        // the other keys on this grid line
  std::string key;         // the key bisected
  double lo = 0.0, hi = 0.0;  // the neighbouring grid values that bracket it
  std::optional<double> predicted;
  std::optional<double> observed;
  int observations = 0;  // simulations spent by the observed bisection
  int branch = 0;        // k-th boundary on its grid line (lower end 0, upper end 1, …)
  // Observed and predicted apart by more than kObservedResolution: what the scenario at the
  // observed boundary configures outside the linear model (outside_linear_model), explained
  // true; empty with explained false when nothing is (a difference the model does not explain).
  bool differs = false;
  std::vector<std::string> outside_model;
};

// The observed bisection stops when its bracket is this narrow, relative to its ends.
constexpr double kObservedResolution = 1e-3;
// Sets b.differs and b.outside_model from b.predicted and b.observed.
void explain_difference(const SweepSetup& setup, Boundary& b);

// Between values a and b of `key` (other keys fixed): the predicted boundary.
std::optional<double> bisect_predicted(const SweepSetup& setup, const Assignment& fixed, const std::string& key,
                                       double a, double b);
// The observed one, starting from the observed classes at a and at b ("decaying"/"growing").
std::optional<double> bisect_observed(const SweepSetup& setup, const Assignment& fixed, const std::string& key,
                                      double a, double b, int& observations);

nlohmann::json point_json(const SweepPoint& p);
// point_json read back (a sharded sweep's merge): `keys` in grid order; throws
// nlohmann::json::exception on a point that is not point_json's.
SweepPoint point_from_json(const nlohmann::json& j, const std::vector<std::string>& keys);
nlohmann::json boundary_json(const Boundary& b);
std::string csv_header(const std::vector<GridAxis>& axes);
std::string csv_row(const SweepPoint& p);

}  // namespace doblab::analysis
