// Servo plant: J_m·q̈ = K_τ·sat(I) − τ_dis(t, q, q̇), with I held (ZoH) over each piece.
// Optional `analog` velocity sensor filter as a third state: v̇_f = g_v·(q̇ − v_f).
//
// Integration:
// - linear case (no Coulomb friction, no sine load): exact, x(t0+h) = Φ(h)·x + Γ(h)·u with
//   [Φ Γ; 0 1] = exp([A B; 0 0]·h), u = (K_τ·I − load)/J_m, A = [0 1 0; 0 −b/J 0; 0 g_v −g_v];
// - otherwise classical RK4 with n = max(⌈substeps·h/T_s⌉, ⌈h/h_stiff⌉) sub-steps,
//   h_stiff = 0.1·v_s·J_m/F_c (the tanh slope sets the stiffness), and at most 256 RK4 steps per
//   T_s in all (base steps plus the shorter steps of the near-zero-velocity band control).
// Load steps are breakpoints: a piece that contains t_i is split there.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "core/model/disturbance.hpp"
#include "core/model/plant_params.hpp"

namespace doblab {

struct PlantState {
  double q = 0.0;
  double qdot = 0.0;
  double v_filter = 0.0;  // analog velocity filter output (only with an analog g_v)
};

class ServoPlant {
 public:
  ServoPlant(const PlantParams& params, double sample_time);

  PlantState initial_state() const;
  // Integrates over [t0, t0 + h) with the current held at `current`.
  PlantState advance(const PlantState& s, double t0, double h, double current) const;
  double saturate(double current) const;
  double disturbance_at(double t, const PlantState& s) const;
  bool is_linear() const { return linear_; }
  bool has_analog_filter() const { return analog_gv_ > 0.0; }
  const PlantParams& params() const { return p_; }

 private:
  PlantState advance_piece(const PlantState& s, double t0, double h, double current) const;
  PlantState exact_piece(const PlantState& s, double t0, double h, double current) const;
  PlantState rk4_piece(const PlantState& s, double t0, double h, double current) const;

  struct Discretisation {
    double h = -1.0;
    Eigen::Matrix3d phi;
    Eigen::Vector3d gamma;
  };
  const Discretisation& discretisation(double h) const;

  PlantParams p_;
  double ts_;
  double analog_gv_ = 0.0;
  bool linear_ = true;
  std::vector<double> breakpoints_;  // load step times, sorted
  // Small cache of exact ZoH matrices by piece length (T_s, delay fractions, step splits).
  mutable std::vector<Discretisation> cache_;
  mutable std::size_t cache_next_ = 0;
};

}  // namespace doblab
