// The servo plant's work per sample is bounded for any parameters: the stiffest
// friction the config accepts (F_c·T_s/(J_m·v_s) = 10) still integrates to the right answer, and
// parameters the config would refuse (v_s = 1e-308, F_c = 2^63) end in bounded time without
// undefined behaviour (UBSan: the sub-step count was a float→int overflow).
#include <gtest/gtest.h>

#include <cmath>

#include "core/model/servo_plant.hpp"

using namespace doblab;

namespace {
constexpr double kPlantTs = 1e-4;
PlantParams stiff(double coulomb, double v_s) {
  PlantParams p;
  p.inertia = 0.003;
  p.torque_constant = 0.25;
  p.disturbance.friction = Friction{coulomb, v_s, 0.0};
  return p;
}
}  // namespace

// Constant drive K_τ·I below F_c: the velocity settles where K_τ·I = F_c·tanh(q̇/v_s), i.e.
// q̇* = v_s·atanh(K_τ·I/F_c), at the stiffest accepted friction.
TEST(PlantWorkBound, StiffestAcceptedFrictionReachesTheTanhEquilibrium) {
  const double fc = 0.05, vs = fc * kPlantTs / (10.0 * 0.003);  // ratio exactly 10
  const ServoPlant plant(stiff(fc, vs), kPlantTs);
  PlantState s = plant.initial_state();
  const double current = 0.1;  // K_τ·I = 0.025 = F_c/2
  for (int k = 0; k < 2000; ++k) s = plant.advance(s, k * kPlantTs, kPlantTs, current);
  EXPECT_NEAR(s.qdot, vs * std::atanh(0.5), 1e-6 * vs);
}

// This fails by UBSan (float-cast-overflow aborts in the sanitizer build, scripts/sanitize-test.sh)
// or by the ctest timeout; the states themselves are meaningless for parameters this absurd.
TEST(PlantWorkBound, RefusedParametersStillEndAndStayDefined) {
  int finished = 0;
  for (const auto& [fc, vs] : {std::pair{0.05, 1e-308}, std::pair{9223372036854775808.0, 0.01},
                               std::pair{1e300, 1e-300}}) {
    const ServoPlant plant(stiff(fc, vs), kPlantTs);
    PlantState s = plant.initial_state();
    for (int k = 0; k < 20; ++k) s = plant.advance(s, k * kPlantTs, kPlantTs, (k % 2 ? 1.0 : -1.0) * 1e3);
    ++finished;
  }
  EXPECT_EQ(finished, 3);
}
