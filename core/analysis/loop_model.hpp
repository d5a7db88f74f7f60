// Discrete-time state-space composition of the DOb position loop from the blocks that run in
// core/ (docs/design.md §2), in normalised units J_m = K_τ = K_τn = 1, J_mn = α (the loop depends on
// α, g, T_s, K_P, K_D, g_v and the delay only; τ̂ is carried as τ̂/α to keep the matrix balanced).
//
//   plant      ẋ_p = A_p·x_p + B_p·a,  x_p = [q, q̇] (+ v_f for an `analog` g_v: v̇_f = g_v(q̇ − v_f)),
//              a = K_τ·I/J_m, q̈ = a − β·q̇ with β = b/J_m (viscous friction b·q̇ is linear:
//              G_P(z) is the exact ZoH of K_τ/(J_m·s² + b·s)), exact ZoH with loop delay
//              δ = (d+f)·T_s (zoh_delay.hpp);
//   sensor     q[k] = q(t_k),  v[k] = q̇(t_k) or v_f(t_k); with plant.sensor.position_delay (d_p, f_p)
//              the controller's q[k] = q(t_k − (d_p+f_p)·T_s) (position_delay.hpp): d_p + ⌈f_p⌉ shift
//              states after the controller's, the first (f_p > 0) the exact ZoH solution at
//              t_k + (1−f_p)·T_s: p[k+1] = φ_p·x_p[k] + γ_new·u_new[k] + γ_old·u_old[k];
//   controller x_c[k+1] = A_c·x_c[k] + B_c·[q; v],  I[k] = C_c·x_c[k] + D_c·[q; v] — the matrices are
//              obtained by probing controller_step() (controller.hpp: digital g_v filter, PD,
//              DOb variant) with unit vectors, with q_ref ≡ 0 and no current limit;
//   delay line z_i[k] = I[k−i], i = 1..d+⌈f⌉.
// Coulomb friction, saturation, noise, quantisation, the jitter's spread and loss are not part
// of the model (nonlinear or not time-invariant: outside_linear_model lists those a scenario
// configures); loads are exogenous inputs and do not move the poles.
//
// Loop breaks (L = −H, H the open-loop transfer from the injected signal w to the measured one):
//   position     the controller's position input is w, output q   → L_o(z) = C·C_i·G_P (Eq. 15)
//   plant_input  the command entering the delay line is w, output I[k] → Eq. 5 style break
//   inner        velocity-only plant, K_P = K_D = 0, break at the command → L_i(z) (Eq. 7)
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "core/analysis/zoh_delay.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::analysis {

struct LoopParams {
  double sample_time = 1e-3;
  double alpha = 1.0;
  double dob_bandwidth = 1000.0;  // g_DOb, rad/s
  DobVariant dob_variant = DobVariant::paper;
  double kp = 1000.0;
  double kd = 25.0;
  DerivativeOn derivative_on = DerivativeOn::error;
  std::optional<double> velocity_bandwidth;  // g_v; nullopt = ideal velocity
  VelocityFilter velocity_filter = VelocityFilter::digital;
  double delay_samples = 0.0;  // state path + command path, whole + fraction
  SampleDelay position_delay;  // plant.sensor.position_delay: the PD's position only
  double viscous_rate = 0.0;   // β = b/J_m, 1/s (plant.disturbance.friction.viscous / plant.inertia)

  static LoopParams from(const Scenario& s);
  double x() const { return alpha * dob_bandwidth * sample_time; }
  bool analog_filter() const { return velocity_bandwidth && velocity_filter == VelocityFilter::analog; }
  bool digital_filter() const { return velocity_bandwidth && velocity_filter == VelocityFilter::digital; }
  bool operator==(const LoopParams&) const = default;  // same loop, same analysis
};

// What the scenario configures that the linear model leaves out, one entry each, e.g.
// "Coulomb friction F_c = 0.01 N·m" (empty: the model is the whole loop but for the loads).
std::vector<std::string> outside_linear_model(const Scenario& s);

// Mean loop delay of one link in samples: nominal + the jitter's mean (uniform U[0, s): s/2,
// exponential: s, normal N(0, s²) clamped to ±3s: by quadrature), the delay clipped at 0 as
// link_model does.
double mean_delay_samples(const DelayParams& d);

enum class LoopBreak { none, position, plant_input, inner_open, inner_closed };

// x[k+1] = A·x[k] + B·w[k],  y[k] = C·x[k] + D·w[k]   (B, C empty for a closed loop)
struct DiscreteSystem {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  double D = 0.0;
  double sample_time = 1e-3;
  int velocity_index = -1;  // plant velocity state (used to deflate the inner-loop drift mode)
};

// The plant part does not depend on α or g: compute it once for parameter sweeps.
struct PlantModel {
  DelayedZoh zoh;
  bool with_position = true;
  int velocity_index = 1;     // q̇ in x_p
  int measured_velocity = 1;  // q̇ or v_f in x_p
  int size = 2;
  // Position delay (with_position only): the row of q(t_k + (1−f_p)·T_s) in x_p[k], u_new[k]
  // (the command applied for the last (1−f)·T_s of the interval) and u_old[k] (the first f·T_s).
  SampleDelay position_delay;
  Eigen::RowVectorXd partial_phi;
  double partial_new = 0.0;
  double partial_old = 0.0;
  int position_states() const {
    return with_position ? position_delay.whole + (position_delay.fraction > 0.0 ? 1 : 0) : 0;
  }
};
PlantModel plant_model(const LoopParams& p, bool with_position);

DiscreteSystem compose_loop(const LoopParams& p, LoopBreak brk);
DiscreteSystem compose_loop(const LoopParams& p, LoopBreak brk, const PlantModel& plant);

using Pole = std::complex<double>;

// Eigenvalues with |p| > 1e-9 (the memory states e[k−1], v[k−1] add structural poles at 0),
// sorted by decreasing modulus.
std::vector<Pole> significant_poles(const Eigen::MatrixXd& a);
Eigen::MatrixXd balance(Eigen::MatrixXd a);  // diagonal similarity (powers of 2) before eig
double max_modulus(const std::vector<Pole>& poles);

// Closed outer loop (every state).
std::vector<Pole> outer_poles(const LoopParams& p);
std::vector<Pole> outer_poles(const LoopParams& p, const PlantModel& plant);
// Closed inner loop without the velocity drift mode at z = 1 (a constant velocity is invisible
// to the DOb, which only sees v[k] − v[k−1]); paper variant, no delay: {1 − x}.
std::vector<Pole> inner_poles(const LoopParams& p);
std::vector<Pole> inner_poles(const LoopParams& p, const PlantModel& velocity_plant);

// A pole on the unit circle counts as unstable: stable ⇔ max |p| < 1 − kStabilityTolerance.
constexpr double kStabilityTolerance = 1e-11;
bool is_stable(const std::vector<Pole>& poles);

// Up to kDenseDelayStates shift states the dense composition above is used (the reference,
// O(N³) per eigenproblem); longer delays use the structural form of delayed_loop.hpp (O(N) per
// stability test, O(N²) poles): same results to rounding (tested against each other).
constexpr int kDenseDelayStates = 8;
// The most states of a loop analysed densely (not structured(): a position delay beyond the
// structural core); 108 took 11 s on a 2-vCPU machine.
constexpr int kMaxDenseStates = 110;
// The longest total loop delay the analysis accepts (d = 2000 takes a few seconds).
constexpr double kMaxAnalysisDelaySamples = 2000.0;
bool structured(const PlantModel& plant);
// The states of the loop's dense composition: the plant's, the controller's five, the position
// delay's and the loop delay's shift states.
int dense_states(const PlantModel& plant);
// max |p| < 1 − kStabilityTolerance of the closed outer loop, without computing the poles for
// long delays (argument principle).
bool outer_stable(const LoopParams& p, const PlantModel& plant);

}  // namespace doblab::analysis
