// Measured sensitivities: S_i, T_i, S_o and the plant-input S from a run with a multisine load
// (plant.disturbance.multisine; `doblab analyze CONFIG --measured RUN_DIR`, docs/analysis.md).
//
// Signals of sample k (trajectory.csv): τ_d[k] = tau_dis − b·q̇[k] (the load, held on [t_k, t_k+1);
// tau_dis also holds the viscous friction at t_k, which is part of G_P),
// q̇[k] = qdot (true velocity), I[k] = current (the controller's command), q̈_des[k] = qdd_des.
//   plant       J_m·(q̇[k+1] − q̇[k])/T_s + b·(q[k+1] − q[k])/T_s = ū[k] = K_τ·Ī[k] − τ_d[k]
//               (viscous friction b·q̇ averaged over the interval is b·Δq/T_s exactly),
//               Ī = D(z)·I the command averaged over the interval, loop delay d + f samples:
//               D(z) = z^−d·((1 − f) + f·z^−1)
//   controller  I = F(z)·q̈_des + I_v: F is the DOb's path from q̈_des to I with v ≡ 0 (probed from
//               dob_estimate, so every variant is covered), I_v the velocity path (inner loop)
// At each tone θ = 2π·m/N (a DFT over whole periods in steady state, exact for a periodic
// response; capitals are the tone's DFT coefficients):
//   R_i  = T_d − K_τ·D·F·Q̈_des           the load that reaches the inner loop (outer loop removed)
//   S_i  = −Ū/R_i                        inner loop, break at the command (Eq. 7: ū = −S_i·τ_d)
//   T_i  = K_τ·D·(I − F·Q̈_des)/R_i       its compensation (from the current, not from q̇)
//   S_o  = R_i/T_d                       outer loop, position break (Eq. 15)
//   S_in = −Ū/T_d = S_i·S_o              plant-input break
// since ū = S_i·(K_τ·D·F·q̈_des − τ_d) and q = −S_o·M·τ_d with M the plant + inner loop.
// S_i + T_i = 1 is not built in: it holds when the recorded current and velocity obey the plant.
// Exact (to rounding) for a linear loop — no Coulomb friction, saturation, noise, jitter or
// loss — with a whole-sample loop delay; S_i is exact with a fractional delay too when the
// velocity is ideal or digitally filtered (the velocity only sees the interval average).
// `exact` is claimed only when those conditions hold AND every tone of S_i, T_i, S_o and S_in is
// within kExactTolerance of the prediction (relative complex error |measured − predicted| /
// |predicted|, the largest reported per quantity in `errors`): a fractional delay's S_o and S_in
// (≈ 5 % off) are not exact.
#pragma once

#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/analysis/frequency_response.hpp"
#include "core/model/dob.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::analysis {

using Complex = std::complex<double>;

// One column per signal, index k = row k of trajectory.csv.
struct RunSignals {
  std::vector<double> q;  // for viscous friction; may be empty when b = 0
  std::vector<double> tau_dis;
  std::vector<double> qdot;
  std::vector<double> current;
  std::vector<double> qdd_des;
};

struct MeasuredPoint {
  int harmonic = 0;
  double frequency_hz = 0.0;
  double theta = 0.0;         // ω·T_s
  double load_amplitude = 0.0;  // |τ_d| of this tone, N·m
  Complex s_i, t_i, s_o, s_in;  // measured
  Complex s_i_pred, t_i_pred, s_o_pred, s_in_pred;  // analysis (loop_model.hpp breaks)
};

struct MeasuredPeak {
  double value = 0.0;
  double theta = 0.0;
};

struct MeasuredSensitivity {
  std::vector<MeasuredPoint> points;
  std::int64_t first_sample = 0;   // window [first, first + periods·N)
  std::int64_t periods = 0;
  std::int64_t period_samples = 0;
  std::int64_t settle_samples = 0;  // after the multisine's start
  double settle_modulus = 0.0;      // max|p| used for the settling time
  // Predicted ‖·‖∞ over θ ∈ (0, π] (analysis), and the largest measured tone.
  Peak s_i_peak_pred, t_i_peak_pred, s_o_peak_pred, s_in_peak_pred;
  MeasuredPeak s_i_peak, t_i_peak, s_o_peak, s_in_peak;
  // The largest relative complex error of each quantity over the tones.
  struct Errors {
    double s_i = 0.0, t_i = 0.0, s_o = 0.0, s_in = 0.0;
  } errors;
  bool exact = true;               // the conditions above hold and every error ≤ kExactTolerance
  std::vector<std::string> notes;  // why not exact, or what to mind
};

constexpr double kExactTolerance = 1e-6;

// F(e^{jθ}): the controller's path q̈_des → I with v ≡ 0 (probed from dob_estimate).
Complex dob_feedforward(const DobParams& dob, double theta);
// D(e^{jθ}) = e^{−jθd}·((1 − f) + f·e^{−jθ}), delay = d + f samples.
Complex interval_delay(double delay_samples, double theta);

// Σ_{n} x[first + n]·e^{−j2π·m·(first + n)/N} over `periods` whole periods of N samples, per
// harmonic m (periods folded first: O(periods·N + N·tones)).
std::vector<Complex> tone_coefficients(const std::vector<double>& x, std::int64_t first, std::int64_t periods,
                                       std::int64_t period_samples, const std::vector<int>& harmonics);

// `run` is the scenario the run was made with (its multisine, plant constants, controller and
// delay invert the record); `predict` the scenario whose analysis is compared (usually the same).
// settle_samples: after the multisine's start; default: the slowest predicted mode decays 1e-9×.
// Throws std::invalid_argument with the reason (no multisine, run too short, loop unstable,
// missing rows).
MeasuredSensitivity measure_sensitivity(const Scenario& run, const Scenario& predict, const RunSignals& signals,
                                        std::optional<std::int64_t> settle_samples = std::nullopt);

}  // namespace doblab::analysis
