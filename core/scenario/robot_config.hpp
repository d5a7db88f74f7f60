// Reading and validating `robot:` and `axes:` (docs/design.md §12), strict like every key:
//   robot.model      planar_2r (the coupled two-link arm, exactly 2 axes) | independent (1–64)
//   robot.substeps   RK4 steps per sample of the coupled arm, 1–256 (planar_2r)
//   robot.controller_processes  per_axis (default: `doblab run` starts one controller per joint,
//                    each with `--axes i`) | one (one controller process serves every joint)
//   robot.gravity    m/s² along −y, [0, 1000] (planar_2r only)
//   robot.links      two {length > 0, mass > 0, com in [0, length], inertia > 0} (planar_2r only)
//   robot.payload    kg at the tip, ≥ 0 (planar_2r only)
//   axes[i]          {plant, controller, expect}: the single-axis keys of docs/design.md §5 per
//                    joint; `controller.alpha` is taken at the initial configuration and payload;
//                    `expect` the joint's (figures, windows, stability, prediction: `doblab check`)
// A planar_2r arm must have M(q) positive definite for every q and every payload it carries; its
// joints take no `plant.substeps` (robot.substeps is the arm's), no analog velocity filter and no
// position delay, and their friction must keep RK4 stable at robot.substeps. Every scenario time
// of a joint that switches (reference step `time`, load steps) takes effect at k = round(t/T_s).
#pragma once

#include <functional>

#include "core/scenario/config_reader.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab {

// The single-axis section readers of core/scenario/config.cpp, for each joint. `effective`
// is the joint's plant with plant.inertia = M_ii at the initial configuration (planar_2r).
struct AxisReaders {
  std::function<void(config::MapReader, PlantParams&)> plant;
  std::function<void(config::MapReader, const PlantParams& effective, ControllerParams&)> controller;
};

// Reads `robot` and `axes` of `top` into s.robot, s.axes (and s.plant, s.controller = axes[0]).
// Needs s.sample_time. Throws ConfigError; without `robot:` it refuses `axes:` and reads nothing.
void read_robot(config::MapReader& top, Scenario& s, const AxisReaders& read);

// After `faults:`: payload_change only on a planar_2r arm (M(q) positive definite at its mass),
// without an axis; with `robot:` every other fault names its joint (`axis: i`) and is one a joint
// takes: delay, loss, sensor_freeze, sensor_bias, sensor_noise (an independent joint also
// load_pulse); `axis` is refused without `robot:`.
void check_robot_faults(config::MapReader& top, const Scenario& s);
// After `expect:`: a robot's top-level expect: is about the whole run (diverged, complete, the
// worst joint's classification, events); each joint's figures are its axes[i].expect.
void check_robot_expect(config::MapReader& top, const Scenario& s);

}  // namespace doblab
