// The coupled two-link arm over one sample interval (docs/design.md §12), for the joints' plant
// loops (plant_loop.hpp: each joint keeps its sensor, link model and command timeline; the arm
// integrates them together).
// On [t_k, t_k+1) each joint i holds its ZoH pieces (command_timeline.hpp); the arm splits the
// interval at every piece boundary of either joint and integrates each part [a, b) (fractions
// of T_s) with ⌈substeps·(b − a)⌉ classical RK4 steps of core/model/planar_2r.hpp, each joint's
// torque
//   τ_i = K_τ,i·sat_i(I_i) − (load steps + multisine at the part's midpoint)_i
//         − A_i·sin(2π f_i t) − F_c,i·tanh(q̇_i/v_s,i) − b_i·q̇_i
// (its own disturbance, docs/design.md §2; the sine and the friction at every RK4 stage). A
// payload change at sample k takes effect at t_k, q and q̇ continuous.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/loop/command_timeline.hpp"
#include "core/model/planar_2r.hpp"
#include "core/model/servo_plant.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab {

class ArmPlant {
 public:
  explicit ArmPlant(const Scenario& s);  // s.robot: planar_2r, two axes

  // Interval k of both joints from their states at t_k; returns the states at t_k+1.
  std::array<PlantState, 2> advance(std::int64_t k, const std::array<PlantState, 2>& x,
                                    const std::array<const std::vector<ZohPiece>*, 2>& pieces);
  const Planar2r& arm() const { return arm_; }

 private:
  ArmState integrate_part(const ArmState& x, double t0, double a, double b, const std::array<double, 2>& current) const;
  Planar2r arm_;
  std::array<ServoPlant, 2> joints_;  // each joint's amplifier and disturbance parameters
  int substeps_;
  double ts_;
  std::vector<std::pair<std::int64_t, double>> payloads_;  // (k, mass), by k
  std::size_t payload_cursor_ = 0;
  std::vector<double> cuts_;  // the interval's piece boundaries of both joints
};

}  // namespace doblab
