// `doblab analyze`: the whole discrete-time analysis of one scenario (docs/design.md §2, §6).
//   inner loop   poles of the closed DOb loop (drift mode deflated), ‖S_i‖∞, ‖T_i‖∞ numerically
//                and by the closed forms (closed_forms.hpp), Eq. 13/14 verdicts, largest x, g, α,
//                Bode integral (Eq. 8);
//   outer loop   closed-loop poles, max |p|, ‖S_o‖∞ at the position break (Eq. 15) and at the
//                plant-input break, gain/phase margins with crossovers, delay margin in samples;
//   continuous   Eq. 1–6 counterparts (no sampling, no delay);
//   intervals    every stable interval in α (at the configured g) and in g (at the configured α),
//                discrete (with the configured loop delay) and continuous.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/analysis/continuous.hpp"
#include "core/analysis/dominant_mode.hpp"
#include "core/analysis/frequency_response.hpp"
#include "core/analysis/loop_model.hpp"
#include "core/analysis/stability_intervals.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::analysis {

struct AnalysisOptions {
  double gamma_s = 0.5;  // Γ_S of Eq. 13, in (0, 1)
  double gamma_t = 0.5;  // Γ_T of Eq. 14, in (0, 1)
};

struct InnerLoopResult {
  std::vector<Pole> poles;
  Pole pole;  // dominant (largest modulus)
  bool stable = false;
  bool oscillatory = false;
  Peak s_peak;
  Peak t_peak;
  bool closed_form_applies = false;  // paper variant, ideal velocity, no delay
  double s_peak_closed_form = 0.0;
  double t_peak_closed_form = 0.0;
  double bode_integral = 0.0;
  double eq13_x_max = 0.0;
  double eq14_x_max = 0.0;
  bool eq13_holds = false;  // numerical ‖S_i‖∞ ≤ 1/Γ_S (and the loop stable)
  bool eq14_holds = false;
  // Eq. 13/14 limits of this loop (delay, filter, variant included): the largest x, α varied at
  // the configured g, with the inner loop stable and the numerical peak within 1/Γ; equal to
  // the closed forms when those apply; nullopt for delays beyond kDenseDelayStates.
  std::optional<double> eq13_x_max_loop;
  std::optional<double> eq14_x_max_loop;
  double x_max = 0.0;       // min(Eq. 13, Eq. 14) of this loop (closed form when it applies)
  double g_max = 0.0;       // x_max/(α·T_s), capped by the stable g interval (analyze)
  double alpha_max = 0.0;   // x_max/(g·T_s), capped by the stable α interval (analyze)
  std::string g_max_limited_by = "Eq. 13/14";
  std::string alpha_max_limited_by = "Eq. 13/14";
};

struct OuterLoopResult {
  std::vector<Pole> poles;
  double max_pole_modulus = 0.0;
  bool stable = false;
  Peak s_peak;        // position break (Eq. 15)
  Peak s_peak_input;  // plant-input break
  Margins position;
  Margins input;
  DominantMode dominant;  // ζ, ω_n, time constant, samples to change 10×
};

struct ContinuousResult {
  bool eq6_holds = false;
  double eq6_alpha_min = 0.0;  // ideal-velocity Routh bound (Eq. 6)
  bool stable = false;         // with g_v when configured
  std::vector<std::complex<double>> poles;
  continuous::ContinuousPeaks peaks;
  std::vector<StableInterval> alpha_intervals;
  std::vector<StableInterval> g_intervals;
};

struct AnalysisResult {
  Scenario scenario;
  LoopParams loop;
  AnalysisOptions options;
  double alpha = 0.0;
  double x = 0.0;
  InnerLoopResult inner;
  OuterLoopResult outer;
  ContinuousResult continuous;
  std::vector<StableInterval> alpha_intervals;
  std::vector<StableInterval> g_intervals;
  std::vector<std::string> flags;  // failing constraints, in words
};

// A loop outside what the analysis handles; key() is the scenario key to blame (its file:line).
class AnalysisRangeError : public std::invalid_argument {
 public:
  AnalysisRangeError(std::string key, const std::string& what) : std::invalid_argument(what), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Throws AnalysisRangeError naming the key when the loop is outside what the analysis
// handles: total loop delay > kMaxAnalysisDelaySamples, x = α·g·T_s not in (0, 1e6], non-finite
// or |gain| > 1e12.
void check_analysis_range(const LoopParams& p);
// Throws std::invalid_argument when Γ_S or Γ_T is outside (0, 1), or check_analysis_range fails.
AnalysisResult analyze(const Scenario& s, const AnalysisOptions& options = {});

// Largest x (α varied at p's g) with the inner loop stable and ‖S_i‖∞ (sensitivity) or ‖T_i‖∞
// within `limit`; nullopt for delays beyond kDenseDelayStates.
std::optional<double> inner_x_limit(const LoopParams& p, const PlantModel& velocity_plant, bool sensitivity,
                                    double limit);

// The pieces, reusable by `design` and the tests.
InnerLoopResult analyze_inner(const LoopParams& p, const AnalysisOptions& options);
OuterLoopResult analyze_outer(const LoopParams& p);
IntervalScan alpha_scan(const LoopParams& p);
IntervalScan g_scan(const LoopParams& p);
std::vector<StableInterval> discrete_alpha_intervals(const LoopParams& p);
std::vector<StableInterval> discrete_g_intervals(const LoopParams& p);

nlohmann::json to_json(const AnalysisResult& r);
nlohmann::json intervals_json(const std::vector<StableInterval>& intervals);
nlohmann::json pole_json(const Pole& p);
std::string human_report(const AnalysisResult& r);

}  // namespace doblab::analysis
