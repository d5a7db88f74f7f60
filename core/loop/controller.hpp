// The DOb-based robust position controller, one call per state sample (docs/design.md §2):
//   q_ref[k] = reference(t_k)
//   v̄[k]    = v[k], or the digital g_v filter of the samples (velocity_filter.hpp)
//   q̈_des[k] = PD(q_ref[k] − q[k])                              (pd.hpp)
//   τ̂[k]     = DOb(v̄[k], q̈_des[k])                                (dob.hpp)
//   I[k]      = sat((J_mn·q̈_des[k] + τ̂[k]) / K_τn, ±I_max)
// The controller always uses the nominal T_s in its filters.
#pragma once

#include <cstdint>
#include <optional>

#include "core/model/dob.hpp"
#include "core/model/pd.hpp"
#include "core/scenario/scenario.hpp"
#include "core/model/velocity_filter.hpp"

namespace doblab {

struct ControllerConfig {
  double sample_time = 1e-4;
  PdGains pd;
  DobParams dob;
  ReferenceParams reference;
  std::optional<double> current_limit;
  double digital_gv_ts = 0.0;  // g_v·T_s of the digital velocity filter; 0 = none

  static ControllerConfig from(const Scenario& s);
};

struct ControllerState {
  PdState pd;
  DobState dob;
  VelocityFilterState velocity;
};

struct ControllerOutput {
  double q_ref = 0.0;
  double qdd_des = 0.0;
  double tau_hat = 0.0;
  double current = 0.0;
};

ControllerOutput controller_step(const ControllerConfig& c, ControllerState& s, std::int64_t k, double q, double v);

}  // namespace doblab
