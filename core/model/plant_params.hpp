// The parameters of the servo plant (core/model/servo_plant.hpp: J_m·q̈ = K_τ·sat(I) − τ_dis)
// and of its sensor (core/model/sensor.hpp: encoder quantum, velocity filter and noise, position
// delay), apart from the blocks themselves so that the scenario aggregates them without the
// plant's Eigen matrices or the sensor's random engine.
#pragma once

#include <cstdint>
#include <optional>

#include "core/model/disturbance.hpp"
#include "core/model/position_delay.hpp"
#include "core/model/velocity_filter.hpp"

namespace doblab {

struct SensorParams {
  std::optional<double> velocity_bandwidth;  // g_v, rad/s; nullopt = ideal velocity
  VelocityFilter velocity_filter = VelocityFilter::digital;
  double velocity_noise_std = 0.0;           // rad/s
  std::optional<std::int64_t> encoder_counts;  // counts per revolution
  std::uint64_t seed = 1;
  PositionDelayParams position_delay;          // q to the controller is q(t_k − (d+f)·T_s)
};

struct PlantParams {
  double inertia = 0.003;          // J_m
  double torque_constant = 0.25;   // K_τ
  std::optional<double> current_limit;
  double initial_position = 0.0;
  double initial_velocity = 0.0;
  DisturbanceParams disturbance;
  SensorParams sensor;
  int watchdog_samples = 20;
  int substeps = 8;  // minimum RK4 sub-steps per sample when friction or sine load is present
};

}  // namespace doblab
